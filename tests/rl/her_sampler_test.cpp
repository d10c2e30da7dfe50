// Tests of HerSampler: the "future" relabelling (fraction, range of the future step), what is
// gathered, the rewards from the environment's compute_reward, coverage, determinism, the ±200
// clip, the normaliser samples from the recent episodes, errors, and no allocation.

#include "rl/her_sampler.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <vector>

#include "rl/point_goal_env.h"
#include "tests/rl/allocation_counter.h"

namespace nsr::rl {
namespace {

constexpr int kObs = 6, kGoal = 3, kAction = 4, T = 50, kBatch = 256;

// Episode k: the observation says (k, t), the achieved goal moves 0.1 per step along x (so two
// different steps are always more than the 0.05 threshold apart), the desired goal is far from
// every achieved goal, and the action says (k, t).
Episode make_episode(int k) {
  Episode episode(kObs, kGoal, kAction, T);
  for (int t = 0; t <= T; ++t) {
    episode.observations.col(t) << float(k), float(t), 0.5f, -0.5f, 1.0f, 2.0f;
    episode.achieved_goals.col(t) << 0.1f * float(t), float(k), 0.0f;
  }
  episode.desired_goal << -1.0f, float(k), 5.0f;
  for (int t = 0; t < T; ++t) episode.actions.col(t) << float(k), float(t), 0.25f, -0.25f;
  return episode;
}

// A FIFO buffer of capacity_episodes that stored episodes 0 .. episodes - 1 in order.
EpisodeBuffer make_buffer(int episodes, int capacity_episodes = 100) {
  EpisodeBuffer buffer(kObs, kGoal, kAction, T, std::int64_t(capacity_episodes) * T);
  for (int k = 0; k < episodes; ++k) buffer.store(make_episode(k));
  return buffer;
}

Transitions make_transitions(int batch = kBatch) {
  return Transitions(kObs, kGoal, kAction, batch);
}

// ---------------------------------------------------------------------------------------------
// Relabelling
// ---------------------------------------------------------------------------------------------

TEST(HerSampler, FutureProbabilityIsOneMinusOneOverOnePlusK) {
  PointGoalEnv env;
  EXPECT_DOUBLE_EQ(HerSampler(env, kBatch).future_probability(), 0.8);
  EXPECT_DOUBLE_EQ(HerSampler(env, kBatch, 0).future_probability(), 0.0);
  EXPECT_DOUBLE_EQ(HerSampler(env, kBatch, 1).future_probability(), 0.5);
}

TEST(HerSampler, RelabelsFourFifthsOfTheSamples) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  const EpisodeBuffer buffer = make_buffer(20);
  Transitions out = make_transitions();
  Random rng(3);
  long relabelled = 0, total = 0;
  for (int batch = 0; batch < 200; ++batch) {
    sampler.sample(buffer, rng, out);
    for (int i = 0; i < kBatch; ++i) relabelled += out.relabelled[i];
    total += kBatch;
  }
  EXPECT_NEAR(double(relabelled) / double(total), 0.8, 0.02);
}

TEST(HerSampler, FutureStepLiesBetweenTheNextAndTheLastStep) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  const EpisodeBuffer buffer = make_buffer(5);
  Transitions out = make_transitions();
  Random rng(4);
  bool saw_next = false, saw_last_from_early = false;
  for (int batch = 0; batch < 100; ++batch) {
    sampler.sample(buffer, rng, out);
    for (int i = 0; i < kBatch; ++i) {
      const int t = out.steps[i], future = out.future_steps[i];
      ASSERT_GE(t, 0);
      ASSERT_LT(t, T);
      ASSERT_GE(future, t + 1);
      ASSERT_LE(future, T);
      saw_next |= future == t + 1;
      saw_last_from_early |= t < T / 2 && future == T;
    }
  }
  EXPECT_TRUE(saw_next);
  EXPECT_TRUE(saw_last_from_early);  // ag_T (the final achieved goal) is reachable
}

TEST(HerSampler, GathersTheSampledStepsAndGoals) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  const EpisodeBuffer buffer = make_buffer(7);
  Transitions out = make_transitions();
  Random rng(5);
  sampler.sample(buffer, rng, out);
  for (int i = 0; i < kBatch; ++i) {
    const int e = out.episodes[i], t = out.steps[i];
    SCOPED_TRACE(i);
    EXPECT_TRUE(out.observations.col(i) == buffer.observation(e, t));
    EXPECT_TRUE(out.next_observations.col(i) == buffer.observation(e, t + 1));
    EXPECT_TRUE(out.actions.col(i) == buffer.action(e, t));
    EXPECT_TRUE(out.achieved_next.col(i) == buffer.achieved_goal(e, t + 1));
    if (out.relabelled[i])
      EXPECT_TRUE(out.goals.col(i) == buffer.achieved_goal(e, out.future_steps[i]));
    else
      EXPECT_TRUE(out.goals.col(i) == buffer.desired_goal(e));
    // The episode data encode (k, t): the slot is the episode stored k-th.
    EXPECT_EQ(out.observations(0, i), float(e));
    EXPECT_EQ(out.observations(1, i), float(t));
  }
}

// ---------------------------------------------------------------------------------------------
// Rewards
// ---------------------------------------------------------------------------------------------

TEST(HerSampler, RewardsAreComputeRewardOfNextAchievedAndGoal) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  const EpisodeBuffer buffer = make_buffer(10);
  Transitions out = make_transitions();
  Random rng(6);
  int zero_rewards = 0;
  for (int batch = 0; batch < 20; ++batch) {
    sampler.sample(buffer, rng, out);
    Eigen::VectorXd expected(kBatch);
    env.compute_reward(out.achieved_next.cast<double>(), out.goals.cast<double>(), expected);
    for (int i = 0; i < kBatch; ++i) {
      ASSERT_EQ(out.rewards(i), float(expected(i))) << i;
      // The achieved goals of different steps are 0.1 apart and the desired goal far away, so
      // the reward is 0 exactly when the goal was relabelled with ag_{t+1}.
      const bool relabelled_with_next =
          out.relabelled[i] && out.future_steps[i] == out.steps[i] + 1;
      ASSERT_EQ(out.rewards(i), relabelled_with_next ? 0.0f : -1.0f) << i;
      zero_rewards += relabelled_with_next;
    }
  }
  EXPECT_GT(zero_rewards, 0);
}

// ---------------------------------------------------------------------------------------------
// Coverage and determinism
// ---------------------------------------------------------------------------------------------

TEST(HerSampler, IndicesCoverTheBuffer) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  const EpisodeBuffer buffer = make_buffer(12);
  Transitions out = make_transitions();
  Random rng(8);
  std::set<int> episodes, steps, futures;
  for (int batch = 0; batch < 20; ++batch) {
    sampler.sample(buffer, rng, out);
    episodes.insert(out.episodes.begin(), out.episodes.end());
    steps.insert(out.steps.begin(), out.steps.end());
    futures.insert(out.future_steps.begin(), out.future_steps.end());
  }
  EXPECT_EQ(episodes.size(), 12u);
  EXPECT_EQ(*episodes.begin(), 0);
  EXPECT_EQ(*episodes.rbegin(), 11);
  EXPECT_EQ(steps.size(), std::size_t(T));
  EXPECT_EQ(*futures.begin(), 1);
  EXPECT_EQ(*futures.rbegin(), T);
}

TEST(HerSampler, SameSeedSameBatch) {
  PointGoalEnv env;
  HerSampler sampler_a(env, kBatch), sampler_b(env, kBatch);
  const EpisodeBuffer buffer = make_buffer(9);
  Transitions a = make_transitions(), b = make_transitions(), c = make_transitions();
  Random rng_a(11), rng_b(11), rng_c(12);
  for (int batch = 0; batch < 3; ++batch) {
    sampler_a.sample(buffer, rng_a, a);
    sampler_b.sample(buffer, rng_b, b);
    EXPECT_EQ(a.episodes, b.episodes);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.future_steps, b.future_steps);
    EXPECT_EQ(a.relabelled, b.relabelled);
    EXPECT_TRUE(a.observations == b.observations);
    EXPECT_TRUE(a.goals == b.goals);
    EXPECT_TRUE(a.rewards == b.rewards);
  }
  sampler_b.sample(buffer, rng_c, c);
  EXPECT_NE(a.episodes, c.episodes);
}

TEST(HerSampler, SmallerBatchesAndNoRelabelling) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch, 0);
  const EpisodeBuffer buffer = make_buffer(3);
  Transitions out = make_transitions(17);
  Random rng(13);
  sampler.sample(buffer, rng, out);
  for (int i = 0; i < 17; ++i) {
    EXPECT_EQ(out.relabelled[i], 0);
    EXPECT_TRUE(out.goals.col(i) == buffer.desired_goal(out.episodes[i]));
    EXPECT_EQ(out.rewards(i), -1.0f);
  }
}

// ---------------------------------------------------------------------------------------------
// Clipping
// ---------------------------------------------------------------------------------------------

TEST(HerSampler, ClipsObservationsAndGoalsButNotActions) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch, 0);  // no relabelling: every goal is the desired goal
  EpisodeBuffer buffer(kObs, kGoal, kAction, T, 10 * T);
  Episode episode(kObs, kGoal, kAction, T);
  episode.observations.setConstant(500.0f);
  episode.observations.row(1).setConstant(-300.0f);
  episode.achieved_goals.setZero();
  episode.achieved_goals.row(0).setConstant(250.0f);
  episode.desired_goal << 300.0f, 0.0f, 0.0f;  // 50 from every achieved goal
  episode.actions.setConstant(300.0f);
  buffer.store(episode);
  Transitions out = make_transitions();
  Random rng(14);
  sampler.sample(buffer, rng, out);
  EXPECT_TRUE(out.observations.row(0).isConstant(200.0f));
  EXPECT_TRUE(out.observations.row(1).isConstant(-200.0f));
  EXPECT_TRUE(out.next_observations.row(0).isConstant(200.0f));
  EXPECT_TRUE(out.goals.row(0).isConstant(200.0f));
  EXPECT_TRUE(out.actions.isConstant(300.0f));
  // The rewards come from the unclipped goals (50 apart), not the clipped ones (both 200).
  EXPECT_TRUE(out.rewards.isConstant(-1.0f));
  EXPECT_TRUE(out.achieved_next.row(0).isConstant(250.0f));
}

// ---------------------------------------------------------------------------------------------
// Normaliser samples
// ---------------------------------------------------------------------------------------------

TEST(HerSampler, NormalizerSamplesComeFromTheRecentEpisodes) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  // A full FIFO buffer of 4 that saw 6 episodes: slots 0, 1 hold episodes 4, 5.
  const EpisodeBuffer buffer = make_buffer(6, 4);
  Matrix observations(kObs, 2 * T), goals(kGoal, 2 * T);
  Random rng(15);
  std::set<int> seen;
  long relabelled = 0, total = 0;
  for (int round = 0; round < 100; ++round) {
    sampler.sample_for_normalizer(buffer, 2, rng, observations, goals);
    for (int i = 0; i < 2 * T; ++i) {
      const int k = int(observations(0, i)), t = int(observations(1, i));
      seen.insert(k);
      ASSERT_TRUE(k == 4 || k == 5) << k;
      ASSERT_LT(t, T);                   // s_t with t < T
      ASSERT_EQ(goals(1, i), float(k));  // the goal of the same episode
      const bool is_relabelled = goals(0, i) != -1.0f;
      if (is_relabelled) {
        // ag_future with future in [t + 1, T].
        const float x = goals(0, i);
        ASSERT_GE(x, 0.1f * float(t + 1) - 1e-5f);
        ASSERT_LE(x, 0.1f * float(T) + 1e-5f);
      }
      relabelled += is_relabelled;
      ++total;
    }
  }
  EXPECT_EQ(seen, (std::set<int>{4, 5}));
  EXPECT_NEAR(double(relabelled) / double(total), 0.8, 0.03);

  // One recent episode: only the last one.
  sampler.sample_for_normalizer(buffer, 1, rng, observations.leftCols(T), goals.leftCols(T));
  EXPECT_TRUE(observations.leftCols(T).row(0).isConstant(5.0f));
}

TEST(HerSampler, NormalizerSamplesAreClipped) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  EpisodeBuffer buffer(kObs, kGoal, kAction, T, 10 * T);
  Episode episode(kObs, kGoal, kAction, T);
  episode.observations.setConstant(-1000.0f);
  episode.achieved_goals.setConstant(900.0f);
  episode.desired_goal.setConstant(900.0f);
  buffer.store(episode);
  Matrix observations(kObs, T), goals(kGoal, T);
  Random rng(16);
  sampler.sample_for_normalizer(buffer, 1, rng, observations, goals);
  EXPECT_TRUE(observations.isConstant(-200.0f));
  EXPECT_TRUE(goals.isConstant(200.0f));
}

// ---------------------------------------------------------------------------------------------
// Errors and allocation
// ---------------------------------------------------------------------------------------------

TEST(HerSampler, RejectsBadInputs) {
  PointGoalEnv env;
  EXPECT_THROW(HerSampler(env, 0), std::invalid_argument);
  EXPECT_THROW(HerSampler(env, kBatch, -1), std::invalid_argument);
  HerSampler sampler(env, kBatch);
  Random rng(17);
  Transitions out = make_transitions();
  const EpisodeBuffer empty = make_buffer(0);
  EXPECT_THROW(sampler.sample(empty, rng, out), std::invalid_argument);
  const EpisodeBuffer buffer = make_buffer(2);
  Transitions too_big = make_transitions(kBatch + 1);
  EXPECT_THROW(sampler.sample(buffer, rng, too_big), std::invalid_argument);
  Transitions wrong_obs(kObs + 1, kGoal, kAction, kBatch);
  EXPECT_THROW(sampler.sample(buffer, rng, wrong_obs), std::invalid_argument);
  Transitions wrong_action(kObs, kGoal, kAction + 1, kBatch);
  EXPECT_THROW(sampler.sample(buffer, rng, wrong_action), std::invalid_argument);
  EpisodeBuffer other_goal(kObs, kGoal + 1, kAction, T, 10 * T);
  other_goal.store(Episode(kObs, kGoal + 1, kAction, T));
  Transitions other_goal_out(kObs, kGoal + 1, kAction, kBatch);
  EXPECT_THROW(sampler.sample(other_goal, rng, other_goal_out), std::invalid_argument);

  Matrix observations(kObs, T), goals(kGoal, T), short_goals(kGoal, T - 1);
  EXPECT_THROW(sampler.sample_for_normalizer(buffer, 3, rng, observations, goals),
               std::invalid_argument);
  EXPECT_THROW(sampler.sample_for_normalizer(buffer, 0, rng, observations, goals),
               std::invalid_argument);
  EXPECT_THROW(sampler.sample_for_normalizer(buffer, 1, rng, observations, short_goals),
               std::invalid_argument);
  EXPECT_THROW(Transitions(kObs, kGoal, kAction, 0), std::invalid_argument);
}

TEST(HerSampler, SamplingAllocatesNothing) {
  PointGoalEnv env;
  HerSampler sampler(env, kBatch);
  const EpisodeBuffer buffer = make_buffer(30);
  Transitions out = make_transitions();
  Transitions smaller = make_transitions(100);
  Matrix observations(kObs, T), goals(kGoal, T);
  Random rng(18);
  const long before = test_support::heap_allocations();
  for (int batch = 0; batch < 10; ++batch) {
    sampler.sample(buffer, rng, out);
    sampler.sample(buffer, rng, smaller);
    sampler.sample_for_normalizer(buffer, 2, rng, observations, goals);
  }
  EXPECT_EQ(test_support::heap_allocations() - before, 0);
  // The counting works: a new batch allocates.
  const Transitions fresh = make_transitions(8);
  EXPECT_GT(test_support::heap_allocations() - before, 0);
  EXPECT_EQ(fresh.batch_size(), 8);
}

}  // namespace
}  // namespace nsr::rl
