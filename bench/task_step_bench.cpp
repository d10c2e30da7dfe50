// Speed of the four Fetch tasks through the goal-environment interface (sim/fetch_env): env
// steps per second under uniform random actions with a reset every 50 steps (reset time
// included), one env on one thread, as the MuJoCo baselines of reference-numbers.md section
// 10.1 were measured (MuJoCo 2.2.2 in C++, one core: Reach 1772, Push 1403, PickAndPlace 1500,
// Slide 1324 env steps/s). With sim/vector_env, also FetchPush with 2 envs on 1 and 2 threads.
//
//   ./build/bench/task_step_bench            (or --benchmark_filter=TaskStep)

#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <string>

#include "sim/fetch_env.h"

#if __has_include("sim/vector_env.h")
#include "sim/vector_env.h"
#define NSR_HAVE_VECTOR_ENV 1
#endif

namespace {

constexpr int kEpisodeSteps = 50;

// MuJoCo one-core env steps/s of a task (reference-numbers.md 10.1).
double mujoco_steps_per_s(const std::string& id) {
  if (id == "FetchReach") return 1772.0;
  if (id == "FetchPush") return 1403.0;
  if (id == "FetchPickAndPlace") return 1500.0;
  return 1324.0;  // FetchSlide
}

Eigen::Vector4d random_action(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  return {uniform(rng), uniform(rng), uniform(rng), uniform(rng)};
}

// One env step of `id`; every 50th iteration also resets. Rates are per second of the
// thread's CPU time (robust to other processes on the machine); the vector benchmark below uses
// wall-clock time, as its worker threads' time is not the calling thread's.
// `exact`: MuJoCo's exact arm model (the default), else the approximation.
void BM_TaskStep(benchmark::State& state, const std::string& id, bool exact) {
  nsr::sim::FetchTaskConfig config = nsr::sim::FetchTaskConfig::from_id(id);
  config.exact_mujoco_joints = exact;
  auto env = std::make_unique<nsr::sim::FetchEnv>(config);
  env->reset(std::uint64_t{1});
  std::mt19937_64 rng(2);
  Eigen::VectorXd action(4);
  long steps = 0;
  double checksum = 0.0;
  for (auto _ : state) {
    if (steps > 0 && steps % kEpisodeSteps == 0) env->reset();
    action = random_action(rng);
    checksum += env->step(action).observation.observation(0);
    ++steps;
  }
  benchmark::DoNotOptimize(checksum);
  const double mujoco = mujoco_steps_per_s(id);
  state.counters["env_steps_per_s"] =
      benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  state.counters["x_mujoco"] =
      benchmark::Counter(double(steps) / mujoco, benchmark::Counter::kIsRate);
  state.counters["mujoco_steps_per_s"] = mujoco;
}
BENCHMARK_CAPTURE(BM_TaskStep, FetchReach, std::string("FetchReach"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TaskStep, FetchReach_approximate, std::string("FetchReach"), false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TaskStep, FetchPush, std::string("FetchPush"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TaskStep, FetchPush_approximate, std::string("FetchPush"), false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TaskStep, FetchPickAndPlace, std::string("FetchPickAndPlace"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TaskStep, FetchPickAndPlace_approximate, std::string("FetchPickAndPlace"),
                  false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TaskStep, FetchSlide, std::string("FetchSlide"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TaskStep, FetchSlide_approximate, std::string("FetchSlide"), false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0);

#ifdef NSR_HAVE_VECTOR_ENV
// FetchPush, 2 envs stepped together on state.range(0) threads; one iteration steps both, a
// reset of both every 50 iterations. Counts env steps of all envs per wall-clock second.
void BM_VectorPush2Envs(benchmark::State& state) {
  const int num_envs = 2;
  const int num_threads = static_cast<int>(state.range(0));
  nsr::sim::VectorEnv vec("FetchPush", num_envs, num_threads, 1);
  vec.reset();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXd actions(4, num_envs);
  long iterations = 0;
  for (auto _ : state) {
    if (iterations > 0 && iterations % kEpisodeSteps == 0) vec.reset();
    for (Eigen::Index i = 0; i < actions.size(); ++i) actions.data()[i] = uniform(rng);
    vec.step(actions);
    ++iterations;
  }
  const double steps = double(iterations) * num_envs;
  state.counters["env_steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["x_mujoco"] =
      benchmark::Counter(steps / mujoco_steps_per_s("FetchPush"), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VectorPush2Envs)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
#endif

}  // namespace

BENCHMARK_MAIN();
