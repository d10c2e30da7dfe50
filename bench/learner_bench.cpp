// Speed of the learner (rl/): minibatch updates per second of DDPG+HER with the RND and the
// sample weighting, at batch 256 and 2048, on one and two threads, for the weightings `none`,
// `nsr` and `counts` (three passes per update); the achieved GFLOP/s of the matrix products;
// and a whole training step of one FetchPush worker (HER sample from the replay buffer,
// normalisation, RND novelty and weights, update, RND step). The PyTorch reference (the NSR
// reference code's learner, torch 1.13.1 from Debian with OpenBLAS 0.3.21, torch 1 thread) measured
// on this machine kind (2-vCPU Intel Xeon, AVX-512, Debian 12; medians of 5 runs):
//   batch 256: 90.1 updates/s (DDPG-HER), 86.4 (NSR); batch 2048: 12.9 / 13.2; best two-core
//   figures 101.8 (256, NSR) and 18.9 (2048, DDPG-HER); whole NSR training step 62.1/s (256),
//   8.2/s (2048).
//
//   ./build/bench/learner_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>

#include "rl/ddpg_learner.h"
#include "rl/random_network_distillation.h"
#include "rl/sample_weighting.h"
#include "rl/thread_pool.h"
#include "rl/trainer.h"
#include "rl/update_batch.h"
#include "sim/fetch_env.h"

namespace {

using namespace nsr::rl;

// The object tasks' sizes.
constexpr int kObservationSize = 25, kGoalSize = 3, kActionSize = 4;

// Multiply-adds of a forward pass through `network`, per sample.
double forward_macs(const Mlp& network) {
  double macs = 0.0;
  for (const DenseLayer& layer : network.layers())
    macs += double(layer.input_size()) * layer.output_size();
  return macs;
}

// Multiply-adds of the input gradients of every layer but the first, per sample.
double hidden_input_gradient_macs(const Mlp& network) {
  return forward_macs(network) -
         double(network.layers().front().input_size()) * network.layers().front().output_size();
}

// Floating-point operations of one learner update and RND step per sample, as this code does
// them: target actor and critic forward; actor forward; critic forward over [x, a] and
// [x, pi(x)]; critic weight gradients ([x, a] only) and input gradients (both, the action rows
// only at the first layer); actor weight and hidden input gradients; RND forwards, predictor
// weight and hidden input gradients.
double flops_per_sample(const DdpgLearner& learner, const RandomNetworkDistillation& rnd) {
  const Mlp& actor = learner.actor();
  const Mlp& critic = learner.critic();
  const double first_critic_action_rows =
      double(kActionSize) * critic.layers().front().output_size();
  const double macs = 2.0 * forward_macs(actor) + 3.0 * forward_macs(critic) +  // forwards
                      forward_macs(critic) +                                    // critic dW
                      2.0 * (hidden_input_gradient_macs(critic) + first_critic_action_rows) +
                      forward_macs(actor) + hidden_input_gradient_macs(actor) +  // actor backward
                      forward_macs(rnd.target()) + 2.0 * forward_macs(rnd.predictor()) +
                      hidden_input_gradient_macs(rnd.predictor());
  return 2.0 * macs;
}

// One update as the reference's train() does it: RND novelty of the next observations, the
// weights, the DDPG update (three passes for `counts`), the RND step. Random normalised inputs.
void BM_Update(benchmark::State& state, WeightingMode mode) {
  const int batch = int(state.range(0));
  const int threads = int(state.range(1));
  std::unique_ptr<ThreadPool> pool;
  if (threads > 1) pool = std::make_unique<ThreadPool>(threads);
  Random random(1);
  RandomNetworkDistillation rnd(kObservationSize, batch, random);
  DdpgLearner learner(kObservationSize, kGoalSize, kActionSize, batch, 1, random, {}, pool.get());
  SampleWeighting weighting(mode, {}, batch);
  UpdateBatch update_batch(kObservationSize, kGoalSize, kActionSize, 1, batch);
  update_batch.states.setRandom();
  update_batch.next_states.setRandom();
  update_batch.actions.setRandom();
  update_batch.rewards = -Vector::Ones(batch);
  Vector novelty(batch);
  LocalReducer reducer;
  long updates = 0;
  for (auto _ : state) {
    rnd.compute_novelty(update_batch.next_states.topRows(kObservationSize), novelty);
    weighting.compute(novelty, random);
    for (int pass = 0; pass < weighting.passes(); ++pass) {
      update_batch.critic_weights = weighting.critic_weights(pass);
      update_batch.actor_weights = weighting.actor_weights(pass);
      update_batch.action_penalty_weights = weighting.action_penalty_weights(pass);
      benchmark::DoNotOptimize(learner.update(update_batch, reducer));
    }
    benchmark::DoNotOptimize(rnd.train());
    ++updates;
  }
  const double flops =
      flops_per_sample(learner, rnd) * batch * (mode == WeightingMode::kCounts ? 3.0 : 1.0);
  state.counters["updates_per_s"] =
      benchmark::Counter(double(updates), benchmark::Counter::kIsRate);
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(double(updates) * flops * 1e-9, benchmark::Counter::kIsRate);
  state.counters["MFLOP_per_sample"] = flops_per_sample(learner, rnd) * 1e-6;
}

// A whole training step of one FetchPush worker with NSR: HER sample from a buffer of real
// episodes, normalisation, novelty and weights, update, RND step (Trainer::run_update).
void BM_TrainingStep(benchmark::State& state) {
  TrainerSettings settings;
  settings.batch_size = int(state.range(0));
  settings.threads = int(state.range(1));
  settings.rollouts_per_worker = 4;
  settings.updates_per_cycle = 1;
  settings.evaluation_episodes_per_worker = 0;
  Trainer trainer(settings, [](int) { return nsr::sim::make_fetch_env("FetchPush"); });
  trainer.run_cycle();  // fills the buffer with 4 episodes and updates the normalisers
  long steps = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(trainer.run_update());
    ++steps;
  }
  state.counters["steps_per_s"] = benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
}

// The non-finite guard's work in one cycle of the paper's protocol (Trainer::run_cycle): 8
// workers x 2 rollouts of 50 steps, each step's observations (25), goals (3) and actions (4) of
// all workers checked; 40 updates' three losses; the four networks' parameters (hidden 256)
// once. Compare with a cycle's time (40 BM_TrainingStep/batch:256 plus 800 env steps).
void BM_NonFiniteGuardPerCycle(benchmark::State& state) {
  constexpr int kWorkers = 8, kRolloutSteps = 2 * 50, kUpdates = 40;
  Random random(1);
  DdpgLearner learner(kObservationSize, kGoalSize, kActionSize, 256, 1, random, {}, nullptr);
  Matrix observations = Matrix::Random(kObservationSize, kWorkers);
  Matrix goals = Matrix::Random(kGoalSize, kWorkers);
  Matrix actions = Matrix::Random(kActionSize, kWorkers);
  const double losses[3] = {0.5, -0.1, 0.01};
  const Mlp* networks[4] = {&learner.actor(), &learner.critic(), &learner.target_actor(),
                            &learner.target_critic()};
  for (auto _ : state) {
    bool finite = true;
    for (int t = 0; t < kRolloutSteps; ++t)
      finite &= observations.allFinite() && goals.allFinite() && actions.allFinite();
    for (int u = 0; u < kUpdates; ++u)
      for (double loss : losses) {
        benchmark::DoNotOptimize(loss);
        finite &= std::isfinite(loss);
      }
    for (const Mlp* network : networks) finite &= network->parameters().allFinite();
    benchmark::DoNotOptimize(finite);
  }
}

// Batch x threads.
void update_arguments(benchmark::internal::Benchmark* b) {
  for (int batch : {256, 2048})
    for (int threads : {1, 2}) b->Args({batch, threads});
  b->ArgNames({"batch", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Update, none, WeightingMode::kNone)->Apply(update_arguments);
BENCHMARK_CAPTURE(BM_Update, nsr, WeightingMode::kNsr)->Apply(update_arguments);
BENCHMARK_CAPTURE(BM_Update, counts, WeightingMode::kCounts)->Apply(update_arguments);
BENCHMARK(BM_TrainingStep)->Apply(update_arguments);
BENCHMARK(BM_NonFiniteGuardPerCycle)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
