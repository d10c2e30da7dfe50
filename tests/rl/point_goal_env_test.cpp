// Tests of PointGoalEnv ("PointReach"): spec and observation fields, motion and clipping,
// rewards and success with the Fetch comparisons (d = threshold exactly included), the time
// limit, determinism per seed, and that a P-controller solves it.

#include "rl/point_goal_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "tests/rl/allocation_counter.h"

namespace nsr::rl {
namespace {

// The action of a proportional controller towards the goal, saturating at ±1.
Eigen::VectorXd p_controller(const GoalObservation& observation) {
  Eigen::VectorXd action = Eigen::VectorXd::Zero(4);
  action.head<3>() = (observation.desired_goal - observation.achieved_goal) / 0.05;
  return action.cwiseMax(-1.0).cwiseMin(1.0);
}

// ---------------------------------------------------------------------------------------------
// Spec and observation
// ---------------------------------------------------------------------------------------------

TEST(PointGoalEnv, SpecIsAMiniatureFetchReach) {
  PointGoalEnv env;
  EXPECT_EQ(env.spec().id, "PointReach");
  EXPECT_EQ(env.spec().observation_size, 6);
  EXPECT_EQ(env.spec().goal_size, 3);
  EXPECT_EQ(env.spec().action_size, 4);
  EXPECT_EQ(env.spec().max_episode_steps, 50);
}

TEST(PointGoalEnv, ResetPutsThePointAtTheStartWithAGoalAroundIt) {
  PointGoalEnv env;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const GoalObservation& observation = env.reset(seed);
    ASSERT_EQ(observation.observation.size(), 6);
    EXPECT_TRUE(observation.observation.head<3>() == Eigen::Vector3d::Constant(0.5));
    EXPECT_TRUE(observation.observation.tail<3>().isZero());  // no motion yet
    EXPECT_TRUE(observation.achieved_goal == Eigen::Vector3d::Constant(0.5));
    const Eigen::Vector3d offset = observation.desired_goal - Eigen::Vector3d::Constant(0.5);
    EXPECT_LE(offset.cwiseAbs().maxCoeff(), 0.15);
    EXPECT_EQ(env.elapsed_steps(), 0);
    EXPECT_FALSE(env.result().truncated);
  }
}

TEST(PointGoalEnv, StepMovesByFiveCentimetresPerUnitAction) {
  PointGoalEnv env;
  env.reset(1);
  const Eigen::Vector3d goal = env.goal();
  Eigen::VectorXd action(4);
  action << 1.0, -0.5, 0.0, 0.7;
  const StepResult& result = env.step(action);
  const Eigen::Vector3d expected =
      Eigen::Vector3d(0.5, 0.5, 0.5) + 0.05 * Eigen::Vector3d(1, -0.5, 0);
  EXPECT_TRUE(result.observation.observation.head<3>().isApprox(expected));
  // velocity * dt: the displacement of the step.
  EXPECT_TRUE(
      result.observation.observation.tail<3>().isApprox(Eigen::Vector3d(0.05, -0.025, 0.0)));
  EXPECT_TRUE(result.observation.achieved_goal == result.observation.observation.head<3>());
  EXPECT_TRUE(result.observation.desired_goal == goal);  // constant during the episode
  EXPECT_EQ(env.elapsed_steps(), 1);

  // The 4th component is ignored and the others are clipped to [-1, 1].
  PointGoalEnv other;
  other.reset(1);
  Eigen::VectorXd saturated(4);
  saturated << 7.0, -0.5, 0.0, -1.0;
  EXPECT_TRUE(other.step(saturated).observation.observation == result.observation.observation);
}

TEST(PointGoalEnv, ThePointStaysInTheUnitBox) {
  PointGoalEnvConfig config;
  config.start = Eigen::Vector3d(0.98, 0.01, 0.5);
  PointGoalEnv env(config);
  env.reset(0);
  Eigen::VectorXd action(4);
  action << 1.0, -1.0, 0.0, 0.0;
  const StepResult& result = env.step(action);
  EXPECT_DOUBLE_EQ(result.observation.observation(0), 1.0);
  EXPECT_DOUBLE_EQ(result.observation.observation(1), 0.0);
  EXPECT_NEAR(result.observation.observation(3), 0.02, 1e-12);
  EXPECT_NEAR(result.observation.observation(4), -0.01, 1e-12);
  env.step(action);
  EXPECT_TRUE(env.observation().observation.tail<3>().isZero());  // pushing into the wall
}

TEST(PointGoalEnv, RejectsBadActionsAndConfigs) {
  PointGoalEnv env;
  env.reset(0);
  EXPECT_THROW(env.step(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  PointGoalEnvConfig outside;
  outside.start = Eigen::Vector3d(1.5, 0.5, 0.5);
  EXPECT_THROW(PointGoalEnv{outside}, std::invalid_argument);
  PointGoalEnvConfig no_steps;
  no_steps.max_episode_steps = 0;
  EXPECT_THROW(PointGoalEnv{no_steps}, std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Rewards and success
// ---------------------------------------------------------------------------------------------

TEST(PointGoalEnv, RewardAndSuccessAtTheThreshold) {
  PointGoalEnv env;
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const Eigen::Vector3d at_threshold(0.05, 0.0, 0.0);
  ASSERT_EQ((at_threshold - origin).norm(), 0.05);  // exactly the threshold
  // As FetchEnv: reward -1 only for d > threshold, success only for d < threshold.
  EXPECT_EQ(env.compute_reward(origin, at_threshold), 0.0);
  EXPECT_EQ(env.is_success(origin, at_threshold), 0.0);
  EXPECT_EQ(env.compute_reward(origin, Eigen::Vector3d(0.0501, 0, 0)), -1.0);
  EXPECT_EQ(env.compute_reward(origin, Eigen::Vector3d(0.0499, 0, 0)), 0.0);
  EXPECT_EQ(env.is_success(origin, Eigen::Vector3d(0.0499, 0, 0)), 1.0);
}

TEST(PointGoalEnv, BatchedRewardsEqualPerSampleRewards) {
  PointGoalEnv env;
  Random rng(3);
  constexpr int kN = 200;
  Eigen::MatrixXd achieved(3, kN), desired(3, kN);
  for (int i = 0; i < kN; ++i) {
    for (int k = 0; k < 3; ++k) {
      achieved(k, i) = rng.uniform(0.4, 0.6);
      desired(k, i) = achieved(k, i) + rng.uniform(-0.06, 0.06);
    }
  }
  // Exactly at the threshold, and exactly on the goal.
  achieved.col(0).setZero();
  desired.col(0) << 0.0, 0.0, 0.05;
  desired.col(1) = achieved.col(1);
  Eigen::VectorXd rewards(kN);
  env.compute_reward(achieved, desired, rewards);
  int negative = 0;
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(rewards(i),
              env.compute_reward(Eigen::Vector3d(achieved.col(i)), Eigen::Vector3d(desired.col(i))))
        << i;
    negative += rewards(i) < 0;
  }
  EXPECT_EQ(rewards(0), 0.0);
  EXPECT_EQ(rewards(1), 0.0);
  EXPECT_GT(negative, 0);
  EXPECT_LT(negative, kN);
  Eigen::VectorXd short_rewards(kN - 1);
  EXPECT_THROW(env.compute_reward(achieved, desired, short_rewards), std::invalid_argument);
  EXPECT_THROW(env.compute_reward(achieved.topRows(2), desired.topRows(2), rewards),
               std::invalid_argument);
}

TEST(PointGoalEnv, StepRewardMatchesComputeReward) {
  PointGoalEnv env;
  env.reset(5);
  Random rng(5);
  Eigen::VectorXd action(4);
  for (int t = 0; t < 50; ++t) {
    for (int k = 0; k < 4; ++k) action(k) = rng.uniform(-1.0, 1.0);
    const StepResult& result = env.step(action);
    const Eigen::Vector3d achieved = result.observation.achieved_goal;
    const Eigen::Vector3d desired = result.observation.desired_goal;
    EXPECT_EQ(result.reward, env.compute_reward(achieved, desired));
    EXPECT_EQ(result.is_success, env.is_success(achieved, desired));
  }
}

// ---------------------------------------------------------------------------------------------
// Episodes
// ---------------------------------------------------------------------------------------------

TEST(PointGoalEnv, TruncatedAtFiftySteps) {
  PointGoalEnv env;
  env.reset(2);
  const Eigen::VectorXd action = Eigen::VectorXd::Zero(4);
  for (int t = 1; t <= 50; ++t) {
    const StepResult& result = env.step(action);
    EXPECT_EQ(result.truncated, t == 50) << t;
    EXPECT_FALSE(result.terminated);
  }
  env.reset();
  EXPECT_FALSE(env.result().truncated);
  EXPECT_EQ(env.elapsed_steps(), 0);
}

TEST(PointGoalEnv, DeterministicPerSeed) {
  PointGoalEnv a, b;
  std::vector<Eigen::Vector3d> goals_a, goals_b;
  goals_a.push_back(a.reset(42).desired_goal);
  goals_b.push_back(b.reset(42).desired_goal);
  for (int episode = 0; episode < 5; ++episode) {  // unseeded resets continue the stream
    goals_a.push_back(a.reset().desired_goal);
    goals_b.push_back(b.reset().desired_goal);
  }
  EXPECT_EQ(goals_a, goals_b);
  EXPECT_NE(goals_a[0], goals_a[1]);
  // Reseeding restarts the stream; another seed gives another goal.
  EXPECT_EQ(Eigen::Vector3d(a.reset(42).desired_goal), goals_a[0]);
  EXPECT_NE(Eigen::Vector3d(a.reset(43).desired_goal), goals_a[0]);
  // The constructor's seed is the stream before the first seeded reset.
  PointGoalEnv c({}, 42);
  EXPECT_EQ(Eigen::Vector3d(c.reset().desired_goal), goals_a[0]);
}

TEST(PointGoalEnv, AProportionalControllerSucceeds) {
  PointGoalEnv env;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const GoalObservation* observation = &env.reset(seed);
    int first_success = -1;
    for (int t = 0; t < 50; ++t) {
      const StepResult& result = env.step(p_controller(*observation));
      observation = &result.observation;
      if (result.is_success == 1.0 && first_success < 0) first_success = t;
    }
    // At most 0.15 * sqrt(3) = 0.26 away at 0.05 per step.
    EXPECT_GE(first_success, 0) << seed;
    EXPECT_LE(first_success, 6) << seed;
    EXPECT_EQ(env.result().is_success, 1.0);
    EXPECT_EQ(env.result().reward, 0.0);
  }
}

TEST(PointGoalEnv, ResetAndStepAllocateNothing) {
  PointGoalEnv env;
  Eigen::VectorXd action = Eigen::VectorXd::Constant(4, 0.3);
  Eigen::MatrixXd goals = Eigen::MatrixXd::Random(3, 64);
  Eigen::VectorXd rewards(64);
  const long before = test_support::heap_allocations();
  env.reset(9);
  for (int t = 0; t < 50; ++t) env.step(action);
  env.reset();
  env.compute_reward(goals, goals, rewards);
  EXPECT_EQ(test_support::heap_allocations() - before, 0);
  // The counting works: a new environment allocates.
  const PointGoalEnv other;
  EXPECT_GT(test_support::heap_allocations() - before, 0);
  EXPECT_EQ(other.spec().id, "PointReach");
}

}  // namespace
}  // namespace nsr::rl
