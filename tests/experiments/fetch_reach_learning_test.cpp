// FetchReach is learned by DDPG+HER with and without NSR weights: the learner of rl/ on the
// Bullet task of sim/, with a single worker, 2 rollouts per cycle and 10 cycles per epoch
// (TianhongDai's FetchReach protocol, which reaches ~1.0 within ~5 epochs in MuJoCo). Each run
// stops at the first epoch whose evaluation (10 deterministic episodes, success at the last
// step) reaches 0.9; here that takes 1-3 epochs (3-12 s) for seeds 0-3 of both modes.

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "rl/trainer.h"
#include "sim/fetch_env.h"

namespace nsr::rl {
namespace {

// Epochs each run may take before the test fails.
constexpr int kMaxEpochs = 10;
// The success the project asks of a FetchReach run.
constexpr double kTargetSuccess = 0.9;

// Trains FetchReach with `mode` until an evaluation reaches the target; returns the best rate.
double train_fetch_reach(WeightingMode mode, std::uint64_t seed) {
  TrainerSettings settings;
  settings.workers = 1;
  settings.rollouts_per_worker = 2;
  settings.epochs = kMaxEpochs;
  settings.cycles_per_epoch = 10;
  settings.updates_per_cycle = 40;
  settings.weighting = mode;
  settings.seed = seed;
  Trainer trainer(settings, [](int) { return sim::make_fetch_env("FetchReach"); });
  double best = 0.0;
  trainer.train([&](const CycleReport& report) {
    if (!report.evaluated) return true;
    best = std::max(best, report.success_rate);
    std::printf("[ FetchReach %s ] epoch %d: success %.2f after %lld episodes, %.1f s\n",
                std::string(weighting_mode_name(mode)).c_str(), report.epoch, report.success_rate,
                static_cast<long long>(report.episodes), report.time_total_s);
    return report.success_rate < kTargetSuccess;
  });
  return best;
}

TEST(FetchReachLearning, DdpgHerReachesNinetyPercent) {
  EXPECT_GE(train_fetch_reach(WeightingMode::kNone, 0), kTargetSuccess);
}

TEST(FetchReachLearning, NsrReachesNinetyPercent) {
  EXPECT_GE(train_fetch_reach(WeightingMode::kNsr, 0), kTargetSuccess);
}

}  // namespace
}  // namespace nsr::rl
