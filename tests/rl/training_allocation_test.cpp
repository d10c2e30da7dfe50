// The training loop allocates nothing once built: a learner update, a whole minibatch update of
// the trainer (HER samples, normalisation, novelty, weights, update, RND steps) and a whole
// cycle (rollouts, replay, normalisers, updates, target update, evaluation) on the point env.

#include <gtest/gtest.h>

#include <memory>

#include "rl/point_goal_env.h"
#include "rl/trainer.h"
#include "tests/rl/allocation_counter.h"

namespace nsr::rl {
namespace {

// Small settings of a run on the point env.
TrainerSettings small_settings(WeightingMode mode, int threads) {
  TrainerSettings settings;
  settings.workers = 2;
  settings.rollouts_per_worker = 2;
  settings.cycles_per_epoch = 2;
  settings.updates_per_cycle = 3;
  settings.batch_size = 32;
  settings.evaluation_episodes_per_worker = 2;
  settings.ddpg.hidden_size = 32;
  settings.weighting = mode;
  settings.threads = threads;
  return settings;
}

// Each weighting, on one and two threads.
class TrainingAllocation : public ::testing::TestWithParam<std::tuple<WeightingMode, int>> {};

TEST_P(TrainingAllocation, UpdatesAndCyclesAllocateNothing) {
  const auto [mode, threads] = GetParam();
  Trainer trainer(small_settings(mode, threads),
                  [](int g) { return std::make_unique<PointGoalEnv>(PointGoalEnvConfig{}, g); });
  trainer.run_cycle();  // the first cycle fills the buffers
  long before = test_support::heap_allocations();
  trainer.run_update();
  EXPECT_EQ(test_support::heap_allocations() - before, 0) << "run_update";
  before = test_support::heap_allocations();
  const CycleReport report = trainer.run_cycle();  // the epoch's last cycle: with evaluation
  EXPECT_EQ(test_support::heap_allocations() - before, 0) << "run_cycle";
  EXPECT_TRUE(report.evaluated);
  // The deterministic policy (evaluation videos, nsr eval) allocates nothing either.
  PointGoalEnv env;
  const GoalObservation& observation = env.reset(std::uint64_t{3});
  Eigen::VectorXd action = Eigen::VectorXd::Zero(4);
  before = test_support::heap_allocations();
  trainer.act(observation, action);
  EXPECT_EQ(test_support::heap_allocations() - before, 0) << "act";
  // The counter does see allocations.
  before = test_support::heap_allocations();
  auto vector = std::make_unique<Vector>(Vector::Zero(100));
  EXPECT_GT(test_support::heap_allocations() - before, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Modes, TrainingAllocation,
    ::testing::Combine(::testing::Values(WeightingMode::kNone, WeightingMode::kNsr,
                                         WeightingMode::kRandomScalar, WeightingMode::kCounts),
                       ::testing::Values(1, 2)));

}  // namespace
}  // namespace nsr::rl
