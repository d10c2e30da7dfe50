// Tests of rl/trainer on the point task (no physics): DDPG+HER learns it within seconds with
// the baseline ("none") and with NSR; every weighting mode runs without NaN and with weights in
// its range; "counts" makes 3 optimiser updates per update; the same seed gives bit-identical
// runs and other seeds other runs; two threads agree with one within float tolerance; and the
// reset rejection keeps every stored episode from starting (almost) solved.

#include "rl/trainer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rl/point_goal_env.h"
#include "rl/sample_weighting.h"
#include "rl/tensor.h"
#include "rl/trainer_settings.h"

namespace nsr::rl {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// Point tasks, one per worker, first seeded from the worker index (the trainer reseeds them).
EnvFactory point_envs() {
  return [](int global_index) {
    return std::make_unique<PointGoalEnv>(PointGoalEnvConfig{}, std::uint64_t(300 + global_index));
  };
}

// A small, fast run: 2 cycles of 10 updates of batch 32, networks of 64 units, 1 worker.
TrainerSettings small_settings(WeightingMode mode = WeightingMode::kNsr) {
  TrainerSettings settings;
  settings.epochs = 1;
  settings.cycles_per_epoch = 2;
  settings.updates_per_cycle = 10;
  settings.batch_size = 32;
  settings.buffer_transitions = 20 * 50;
  settings.evaluation_episodes_per_worker = 2;
  settings.weighting = mode;
  settings.ddpg.hidden_size = 64;
  settings.rnd.hidden_size = 64;
  settings.seed = 3;
  return settings;
}

// The learner's parameters: actor, critic and their targets, back to back.
Eigen::VectorXf learner_parameters(const Trainer& trainer) {
  const DdpgLearner& learner = trainer.learner();
  const Vector* blocks[] = {&learner.actor().parameters(), &learner.critic().parameters(),
                            &learner.target_actor().parameters(),
                            &learner.target_critic().parameters()};
  Eigen::Index size = 0;
  for (const Vector* block : blocks) size += block->size();
  Eigen::VectorXf all(size);
  Eigen::Index offset = 0;
  for (const Vector* block : blocks) {
    all.segment(offset, block->size()) = *block;
    offset += block->size();
  }
  return all;
}

// Whether two parameter vectors are equal bit for bit.
bool bit_identical(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), std::size_t(a.size()) * sizeof(float)) == 0;
}

// Runs the trainer to its end; returns the reports.
std::vector<CycleReport> run_all(Trainer& trainer) {
  std::vector<CycleReport> reports;
  trainer.train([&](const CycleReport& report) {
    reports.push_back(report);
    return true;
  });
  return reports;
}

// ---------------------------------------------------------------------------------------------
// Learning the point task
// ---------------------------------------------------------------------------------------------

// The point task with the reference's networks (3 x 256), batch 256, 1 worker, 2 rollouts per
// cycle, 40 updates per cycle, evaluated (10 episodes) after every cycle of the first epoch and
// after every epoch; up to 5 epochs of 10 cycles. Learned: two evaluations in a row reach 0.9.
// Measured (Release, 2 shared cores, about 0.27 s per cycle): seeds 0-4 reach it by cycle 9 in
// both modes (first >= 0.9 at cycles 5-8), and all end the 5 epochs at 1.0.
void expect_point_task_learned(WeightingMode mode) {
  TrainerSettings settings;
  settings.workers = 1;
  settings.rollouts_per_worker = 2;
  settings.epochs = 5;
  settings.cycles_per_epoch = 10;
  settings.updates_per_cycle = 40;
  settings.batch_size = 256;
  settings.evaluate_every_cycle_epochs = 1;
  settings.weighting = mode;
  settings.seed = 0;
  Trainer trainer(settings, point_envs());
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> successes;
  int learned_at_cycle = -1;
  trainer.train([&](const CycleReport& report) {
    EXPECT_TRUE(std::isfinite(report.actor_loss) && std::isfinite(report.critic_loss));
    if (!report.evaluated) return true;
    successes.push_back(report.success_rate);
    const std::size_t n = successes.size();
    if (n >= 2 && successes[n - 1] >= 0.9 && successes[n - 2] >= 0.9)
      learned_at_cycle = int(trainer.cycles_done());
    return learned_at_cycle < 0;
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::string curve;
  for (double s : successes) {
    char text[16];
    std::snprintf(text, sizeof text, " %.2f", s);
    curve += text;
  }
  std::printf("  %s: learned at cycle %d of 50 in %.1f s; successes:%s\n",
              std::string(weighting_mode_name(mode)).c_str(), learned_at_cycle, seconds,
              curve.c_str());
  EXPECT_GT(learned_at_cycle, 0) << "successes:" << curve;
}

TEST(TrainerLearningTest, PointTaskIsLearnedWithinSecondsWithNone) {
  expect_point_task_learned(WeightingMode::kNone);
}

TEST(TrainerLearningTest, PointTaskIsLearnedWithinSecondsWithNsr) {
  expect_point_task_learned(WeightingMode::kNsr);
}

// ---------------------------------------------------------------------------------------------
// The weighting modes
// ---------------------------------------------------------------------------------------------

TEST(TrainerTest, EveryWeightingModeRunsWithoutNan) {
  for (WeightingMode mode : kWeightingModes) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    Trainer trainer(small_settings(mode), point_envs());
    for (const CycleReport& report : run_all(trainer)) {
      EXPECT_TRUE(std::isfinite(report.actor_loss));
      EXPECT_TRUE(std::isfinite(report.critic_loss));
      EXPECT_TRUE(std::isfinite(report.rnd_loss));
      EXPECT_GT(report.rnd_loss, 0.0);
      EXPECT_TRUE(std::isfinite(report.weight_mean) && std::isfinite(report.weight_max));
      switch (mode) {
        case WeightingMode::kNone:
          EXPECT_EQ(report.weight_mean, 1.0);
          EXPECT_EQ(report.weight_max, 1.0);
          break;
        case WeightingMode::kNsr:
        case WeightingMode::kNsrZscore:
        case WeightingMode::kCounts:
        case WeightingMode::kMean:
          EXPECT_GE(report.weight_mean, 1.0);
          EXPECT_LE(report.weight_max, 3.0);
          break;
        case WeightingMode::kRandom:
        case WeightingMode::kRandomScalar:
          break;  // not clamped
      }
    }
    EXPECT_TRUE(learner_parameters(trainer).allFinite());
    // The last update's weights, sample by sample.
    const SampleWeighting& weighting = trainer.worker(0).weighting();
    ASSERT_EQ(weighting.batch_size(), 32);
    const Vector weights = weighting.reference_weights();
    EXPECT_TRUE(weights.allFinite());
    for (int pass = 0; pass < weighting.passes(); ++pass) {
      EXPECT_TRUE(Vector(weighting.critic_weights(pass)).allFinite());
      EXPECT_TRUE(Vector(weighting.actor_weights(pass)).allFinite());
    }
    switch (mode) {
      case WeightingMode::kNone:
        EXPECT_TRUE((weights.array() == 1.0f).all());
        EXPECT_TRUE((weighting.critic_weights().array() == 1.0f).all());
        break;
      case WeightingMode::kNsr:
      case WeightingMode::kNsrZscore:
      case WeightingMode::kCounts:
        EXPECT_GE(weights.minCoeff(), 1.0f);
        EXPECT_LE(weights.maxCoeff(), 3.0f);
        break;
      case WeightingMode::kMean:
        EXPECT_EQ(weights.minCoeff(), weights.maxCoeff());  // one value for the batch
        EXPECT_GE(weights.minCoeff(), 1.0f);
        EXPECT_LE(weights.maxCoeff(), 3.0f);
        break;
      case WeightingMode::kRandom:
      case WeightingMode::kRandomScalar:
        break;
    }
    if (mode == WeightingMode::kCounts) {
      for (Eigen::Index i = 0; i < weighting.counts().size(); ++i)
        EXPECT_EQ(weighting.counts()[i], std::round(weighting.counts()[i]));
    }
  }
}

TEST(TrainerTest, CountsMakesThreeUpdatesPerUpdateCall) {
  const TrainerSettings settings = small_settings(WeightingMode::kCounts);
  Trainer counts(settings, point_envs());
  const auto reports = run_all(counts);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].updates, 3 * settings.updates_per_cycle);
  EXPECT_EQ(reports[1].updates, 2 * 3 * settings.updates_per_cycle);
  EXPECT_EQ(counts.learner().actor_optimizer().step_count(), 2 * 3 * settings.updates_per_cycle);
  EXPECT_EQ(counts.learner().critic_optimizer().step_count(), 2 * 3 * settings.updates_per_cycle);

  Trainer nsr(small_settings(WeightingMode::kNsr), point_envs());
  EXPECT_EQ(run_all(nsr).back().updates, 2 * settings.updates_per_cycle);
}

// ---------------------------------------------------------------------------------------------
// Determinism and threads
// ---------------------------------------------------------------------------------------------

TEST(TrainerTest, TheSameSeedGivesBitIdenticalRuns) {
  for (WeightingMode mode : {WeightingMode::kNsr, WeightingMode::kRandom}) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    TrainerSettings settings = small_settings(mode);
    settings.workers = 2;
    Trainer first(settings, point_envs()), second(settings, point_envs());
    const auto first_reports = run_all(first), second_reports = run_all(second);
    EXPECT_TRUE(bit_identical(learner_parameters(first), learner_parameters(second)));
    EXPECT_TRUE(first.observation_normalizer().mean() == second.observation_normalizer().mean());
    EXPECT_TRUE(first.observation_normalizer().std() == second.observation_normalizer().std());
    for (int k = 0; k < 2; ++k)
      EXPECT_TRUE(first.worker(k).rnd().predictor().parameters() ==
                  second.worker(k).rnd().predictor().parameters());
    ASSERT_EQ(first_reports.size(), second_reports.size());
    for (std::size_t c = 0; c < first_reports.size(); ++c) {
      EXPECT_EQ(first_reports[c].actor_loss, second_reports[c].actor_loss);
      EXPECT_EQ(first_reports[c].critic_loss, second_reports[c].critic_loss);
      EXPECT_EQ(first_reports[c].rnd_loss, second_reports[c].rnd_loss);
      EXPECT_EQ(first_reports[c].weight_mean, second_reports[c].weight_mean);
      EXPECT_EQ(first_reports[c].success_rate, second_reports[c].success_rate);
    }
  }
}

TEST(TrainerTest, DifferentSeedsGiveDifferentRuns) {
  TrainerSettings settings = small_settings();
  Trainer first(settings, point_envs());
  settings.seed += 1;
  Trainer second(settings, point_envs());
  // The initial networks already differ (the learner's stream derives from the seed).
  EXPECT_FALSE(bit_identical(learner_parameters(first), learner_parameters(second)));
  run_all(first);
  run_all(second);
  const Eigen::VectorXf difference = learner_parameters(first) - learner_parameters(second);
  EXPECT_GT(difference.cwiseAbs().maxCoeff(), 1e-3f);
  EXPECT_FALSE(first.observation_normalizer().mean() == second.observation_normalizer().mean());
}

TEST(TrainerTest, TwoThreadsAgreeWithOneWithinFloatTolerance) {
  // Threads split the workers' rollouts and updates and the learner's batch columns; only the
  // order of the gradient sums changes, so the runs agree to float rounding (amplified a little
  // by 20 Adam steps), not necessarily bit for bit.
  TrainerSettings settings = small_settings();
  settings.workers = 2;
  Trainer one_thread(settings, point_envs());
  settings.threads = 2;
  Trainer two_threads(settings, point_envs());
  EXPECT_EQ(two_threads.settings().threads, 2);
  const auto one_reports = run_all(one_thread), two_reports = run_all(two_threads);
  const Eigen::VectorXf one = learner_parameters(one_thread), two = learner_parameters(two_threads);
  const float max_difference = (one - two).cwiseAbs().maxCoeff();
  std::printf("  2 threads vs 1: max |parameter difference| %.3g (%s)\n", max_difference,
              bit_identical(one, two) ? "bit-identical" : "not bit-identical");
  EXPECT_LE(max_difference, 1e-4f);
  for (std::size_t c = 0; c < one_reports.size(); ++c) {
    EXPECT_NEAR(one_reports[c].critic_loss, two_reports[c].critic_loss,
                1e-4 * (1.0 + std::abs(one_reports[c].critic_loss)));
    EXPECT_NEAR(one_reports[c].actor_loss, two_reports[c].actor_loss,
                1e-4 * (1.0 + std::abs(one_reports[c].actor_loss)));
  }
}

// ---------------------------------------------------------------------------------------------
// Reset rejection
// ---------------------------------------------------------------------------------------------

// The distance ||ag_0 - g|| at the start of every episode in worker 0's buffer.
std::vector<float> start_distances(Trainer& trainer) {
  const EpisodeBuffer& buffer = trainer.worker(0).buffer();
  std::vector<float> distances;
  for (int e = 0; e < buffer.size_episodes(); ++e)
    distances.push_back((buffer.achieved_goal(e, 0) - buffer.desired_goal(e)).norm());
  return distances;
}

TEST(TrainerTest, ResetRejectionKeepsEpisodesFromStartingSolved) {
  // Goals lie in a cube of half-width 0.15 around the start, so about half of them are within
  // 0.15 of it; collect 60 episodes (no updates) with and without rejection at 0.15.
  constexpr double kThreshold = 0.15;
  TrainerSettings settings = small_settings(WeightingMode::kNone);
  settings.cycles_per_epoch = 30;
  settings.rollouts_per_worker = 2;
  settings.updates_per_cycle = 0;
  settings.evaluation_episodes_per_worker = 0;
  settings.buffer_transitions = 60 * 50;

  settings.reset_rejection_threshold = std::nullopt;
  Trainer unfiltered(settings, point_envs());
  run_all(unfiltered);
  const std::vector<float> unfiltered_distances = start_distances(unfiltered);
  ASSERT_EQ(unfiltered_distances.size(), 60u);
  int near_starts = 0;
  for (float d : unfiltered_distances) near_starts += d <= kThreshold;
  EXPECT_GE(near_starts, 10);  // so the filtered run below would show a broken rejection

  settings.reset_rejection_threshold = kThreshold;
  Trainer filtered(settings, point_envs());
  run_all(filtered);
  const std::vector<float> filtered_distances = start_distances(filtered);
  ASSERT_EQ(filtered_distances.size(), 60u);
  for (float d : filtered_distances) EXPECT_GT(d, kThreshold - 1e-6);  // float storage
}

// The reference protocol: NSR's constants, and FetchReach evaluated every cycle of epoch 0.
TEST(TrainerSettingsTest, NsrReferenceSettings) {
  const TrainerSettings push = nsr_reference_settings("FetchPush");
  EXPECT_EQ(push.epochs, 50);
  EXPECT_EQ(push.cycles_per_epoch, 50);
  EXPECT_EQ(push.rollouts_per_worker, 1);
  EXPECT_EQ(push.updates_per_cycle, 40);
  EXPECT_EQ(push.batch_size, 256);
  EXPECT_EQ(push.buffer_transitions, 700000);
  EXPECT_EQ(push.evaluation_episodes_per_worker, 10);
  EXPECT_EQ(push.reset_rejection_threshold, 0.02);
  EXPECT_EQ(push.weighting, WeightingMode::kNsr);
  EXPECT_EQ(push.evaluate_every_cycle_epochs, 0);
  EXPECT_EQ(nsr_reference_settings("FetchReach").evaluate_every_cycle_epochs, 1);
  EXPECT_EQ(nsr_reference_settings("FetchReachDense").evaluate_every_cycle_epochs, 1);
}

// The point task, but its observation turns NaN at one step of the first episode: the guard stops
// the cycle there, naming the step and the worker, before the policy acts on it.
class NanAtStepEnv : public PointGoalEnv {
 public:
  explicit NanAtStepEnv(int nan_step) : nan_step_(nan_step) {}
  const StepResult& step(const Eigen::Ref<const Eigen::VectorXd>& action) override {
    StepResult& result = const_cast<StepResult&>(PointGoalEnv::step(action));
    if (++steps_ == nan_step_) result.observation.observation[1] = std::nan("");
    return result;
  }

 private:
  int nan_step_;
  int steps_ = 0;
};

TEST(TrainerNonFiniteGuard, NonFiniteObservationStopsTheCycleNamingStepAndWorker) {
  TrainerSettings settings = small_settings();
  settings.workers = 2;
  Trainer trainer(settings, [](int worker) -> std::unique_ptr<GoalEnv> {
    if (worker == 1) return std::make_unique<NanAtStepEnv>(7);
    return std::make_unique<PointGoalEnv>();
  });
  try {
    trainer.run_cycle();
    ADD_FAILURE() << "no NonFiniteError";
  } catch (const NonFiniteError& e) {
    EXPECT_STREQ(e.what(), "epoch 0, cycle 0, step 7: observation of worker 1 is not finite");
  }
  EXPECT_EQ(trainer.cycles_done(), 0);
}

}  // namespace
}  // namespace nsr::rl
