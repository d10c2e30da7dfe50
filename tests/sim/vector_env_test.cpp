// Tests of VectorEnv: N independent Fetch environments stepped together on a thread pool give
// the same results as one thread and as separate FetchEnvs with the same seeds.

#include "sim/vector_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "sim/fetch_env.h"

namespace nsr::sim {
namespace {

// Uniform random actions for all envs, from a fixed stream.
Eigen::MatrixXd random_actions(std::mt19937_64& rng, int num_envs) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd a(4, num_envs);
  for (int i = 0; i < num_envs; ++i) {
    for (int k = 0; k < 4; ++k) a(k, i) = u(rng);
  }
  return a;
}

// Exact equality of everything an env reports.
void expect_same(const rl::GoalObservation& a, const rl::GoalObservation& b, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.observation.size(), b.observation.size());
  EXPECT_TRUE(a.observation == b.observation) << a.observation.transpose() << "\nvs\n"
                                              << b.observation.transpose();
  EXPECT_TRUE(a.achieved_goal == b.achieved_goal);
  EXPECT_TRUE(a.desired_goal == b.desired_goal);
}

void expect_same(const rl::StepResult& a, const rl::StepResult& b, const char* what) {
  expect_same(a.observation, b.observation, what);
  EXPECT_EQ(a.reward, b.reward) << what;
  EXPECT_EQ(a.is_success, b.is_success) << what;
  EXPECT_EQ(a.truncated, b.truncated) << what;
  EXPECT_EQ(a.terminated, b.terminated) << what;
}

// ---------------------------------------------------------------------------------------------

TEST(VectorEnvTest, SameResultsWithOneTwoAndThreeThreads) {
  constexpr int kEnvs = 4;
  VectorEnv one("FetchPush", kEnvs, 1, 7);
  VectorEnv two("FetchPush", kEnvs, 2, 7);
  VectorEnv three("FetchPush", kEnvs, 3, 7);  // uneven partition
  EXPECT_EQ(one.num_threads(), 1);
  EXPECT_EQ(two.num_threads(), 2);
  EXPECT_EQ(three.num_threads(), 3);
  std::mt19937_64 rng(123);
  // Two episodes (the second reset continues each env's own stream).
  for (int episode = 0; episode < 2; ++episode) {
    one.reset();
    two.reset();
    three.reset();
    for (int i = 0; i < kEnvs; ++i) {
      expect_same(one.observation(i), two.observation(i), "reset, 2 threads");
      expect_same(one.observation(i), three.observation(i), "reset, 3 threads");
    }
    for (int t = 0; t < 50; ++t) {
      const Eigen::MatrixXd actions = random_actions(rng, kEnvs);
      one.step(actions);
      two.step(actions);
      three.step(actions);
      for (int i = 0; i < kEnvs; ++i) {
        expect_same(one.result(i), two.result(i), "step, 2 threads");
        expect_same(one.result(i), three.result(i), "step, 3 threads");
      }
      if (HasFailure()) return;
    }
    for (int i = 0; i < kEnvs; ++i) EXPECT_TRUE(one.result(i).truncated);
  }
}

TEST(VectorEnvTest, EnvIMatchesASingleEnvSeededWithBasePlusI) {
  constexpr int kEnvs = 3;
  constexpr std::uint64_t kBase = 100;
  VectorEnv vec("FetchPickAndPlace", kEnvs, 2, kBase);
  std::vector<std::unique_ptr<FetchEnv>> singles;
  for (int i = 0; i < kEnvs; ++i) singles.push_back(make_fetch_env("FetchPickAndPlace"));

  std::mt19937_64 rng(5);
  for (int episode = 0; episode < 3; ++episode) {
    // Episode 0: seeds base + i; episode 1: the streams continue; episode 2: a new base.
    std::optional<std::uint64_t> base;
    if (episode == 2) base = 40;
    vec.reset(base);
    for (int i = 0; i < kEnvs; ++i) {
      std::optional<std::uint64_t> seed;
      if (episode == 0) seed = kBase + i;
      if (episode == 2) seed = 40 + i;
      expect_same(vec.observation(i), singles[i]->reset(seed), "reset");
    }
    for (int t = 0; t < 20; ++t) {
      const Eigen::MatrixXd actions = random_actions(rng, kEnvs);
      vec.step(actions);
      for (int i = 0; i < kEnvs; ++i) {
        const Eigen::VectorXd a = actions.col(i);
        expect_same(vec.result(i), singles[i]->step(a), "step");
      }
      if (HasFailure()) return;
    }
  }
}

TEST(VectorEnvTest, ResetEnvResetsOneEnvOnItsOwnStream) {
  VectorEnv vec("FetchReach", 2, 2, 11);
  auto single = make_fetch_env("FetchReach");
  vec.reset();
  const Eigen::VectorXd goal0 = vec.observation(0).desired_goal;
  expect_same(vec.observation(1), single->reset(12), "first reset");
  expect_same(vec.reset_env(1), single->reset(), "reset_env continues the stream");
  EXPECT_TRUE(vec.observation(0).desired_goal == goal0);  // env 0 untouched
  EXPECT_THROW(vec.reset_env(2), std::out_of_range);
}

// A step with reset_instead resets the marked envs (continuing their streams, their actions
// unused) and steps the others, with 1 and 2 threads alike.
TEST(VectorEnvTest, StepResetsTheMarkedEnvsInstead) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    VectorEnv vec("FetchPush", 3, threads, 20);
    std::vector<std::unique_ptr<FetchEnv>> singles;
    for (int i = 0; i < 3; ++i) singles.push_back(make_fetch_env("FetchPush"));
    vec.reset();
    for (int i = 0; i < 3; ++i) singles[i]->reset(20 + i);
    std::mt19937_64 rng(5);
    const Eigen::MatrixXd first = random_actions(rng, 3);
    vec.step(first);
    for (int i = 0; i < 3; ++i) singles[i]->step(first.col(i));
    const Eigen::MatrixXd second = random_actions(rng, 3);
    vec.step(second, std::vector<char>{0, 1, 0});
    expect_same(vec.result(0), singles[0]->step(second.col(0)), "env 0 stepped");
    expect_same(vec.observation(1), singles[1]->reset(), "env 1 reset on its stream");
    EXPECT_EQ(vec.env(1).elapsed_steps(), 0);
    expect_same(vec.result(2), singles[2]->step(second.col(2)), "env 2 stepped");
    EXPECT_THROW(vec.step(second, std::vector<char>{0, 1}), std::invalid_argument);
  }
}

TEST(VectorEnvTest, DifferentEnvsDiffer) {
  constexpr int kEnvs = 4;
  VectorEnv vec("FetchPush", kEnvs, 2, 0);
  vec.reset();
  for (int i = 0; i < kEnvs; ++i) {
    for (int j = i + 1; j < kEnvs; ++j) {
      EXPECT_FALSE(vec.observation(i).desired_goal == vec.observation(j).desired_goal) << i << j;
      EXPECT_FALSE(vec.observation(i).achieved_goal == vec.observation(j).achieved_goal) << i << j;
    }
  }
  // The same actions in every env still give different states.
  vec.step(Eigen::MatrixXd::Constant(4, kEnvs, 0.5));
  EXPECT_FALSE(vec.result(0).observation.observation == vec.result(1).observation.observation);
}

TEST(VectorEnvTest, RejectsBadArguments) {
  EXPECT_THROW(VectorEnv("FetchPush", 0, 1, 0), std::invalid_argument);
  EXPECT_THROW(VectorEnv("FetchPush", 1, 0, 0), std::invalid_argument);
  EXPECT_THROW(VectorEnv("FetchNothing", 1, 1, 0), std::invalid_argument);
  VectorEnv vec("FetchReach", 2, 2, 0);
  vec.reset();
  EXPECT_THROW(vec.step(Eigen::MatrixXd::Zero(4, 3)), std::invalid_argument);
  EXPECT_THROW(vec.step(Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
  EXPECT_THROW(vec.observation(-1), std::out_of_range);
  // A non-finite action of one env is refused before any env moves.
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(4, 2);
  bad(2, 1) = std::nan("");
  EXPECT_THROW(vec.step(bad), std::invalid_argument);
  EXPECT_EQ(vec.env(0).elapsed_steps(), 0);
  // ... unless that env is reset instead (its action unused).
  vec.step(bad, std::vector<char>{0, 1});
  EXPECT_EQ(vec.env(0).elapsed_steps(), 1);
  EXPECT_EQ(vec.env(1).elapsed_steps(), 0);
  vec.reset();
  // Still usable after a rejected step.
  vec.step(Eigen::MatrixXd::Zero(4, 2));
  EXPECT_EQ(vec.env(0).elapsed_steps(), 1);
  EXPECT_EQ(vec.env(1).elapsed_steps(), 1);
}

TEST(VectorEnvTest, MoreThreadsThanEnvsIsCapped) {
  VectorEnv vec("FetchReach", 2, 8, 0);
  EXPECT_EQ(vec.num_threads(), 2);
  EXPECT_EQ(vec.num_envs(), 2);
  EXPECT_EQ(vec.spec().action_size, 4);
  vec.reset();
  vec.step(Eigen::MatrixXd::Zero(4, 2));
  EXPECT_EQ(vec.env(1).elapsed_steps(), 1);
}

}  // namespace
}  // namespace nsr::sim
