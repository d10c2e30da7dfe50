// Speed of the four Fetch tasks through the goal-environment interface (sim/fetch_env): env
// steps per second under uniform random actions with a reset every 50 steps (reset time
// included), one env on one thread, as MuJoCo's are measured by the `fetch_mj bench` harness
// (MuJoCo 2.2.2 in C++, one core; bench/compare_with_mujoco.sh). With sim/vector_env, also
// FetchPush with 2 envs on 1 and 2 threads, and the bound that lockstep stepping sets on their
// 2-thread speed-up (BM_LockstepBoundPush2Envs).
//
//   ./build/bench/task_step_bench            (or --benchmark_filter=TaskStep)
//
// The ratio to MuJoCo (x_mujoco) is reported only against MuJoCo's speed measured on the same
// machine, given as NSR_MUJOCO_STEPS_PER_S="FetchReach=2100,FetchPush=1650,..." (env steps/s);
// bench/compare_with_mujoco.sh measures it with that harness and runs this benchmark beside it.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "sim/fetch_env.h"
#include "sim/vector_env.h"

namespace {

constexpr int kEpisodeSteps = 50;

// MuJoCo's one-core env steps/s per task, from NSR_MUJOCO_STEPS_PER_S ("Task=rate,..."): empty
// where it is not set. A malformed value stops the program with a one-line error.
const std::map<std::string, double>& measured_mujoco_speeds() {
  static const std::map<std::string, double> speeds = [] {
    std::map<std::string, double> result;
    const char* text = std::getenv("NSR_MUJOCO_STEPS_PER_S");
    if (text == nullptr) return result;
    std::stringstream list(text);
    std::string entry;
    while (std::getline(list, entry, ',')) {
      const std::size_t equals = entry.find('=');
      char* end = nullptr;
      const double rate =
          equals == std::string::npos ? 0.0 : std::strtod(entry.c_str() + equals + 1, &end);
      if (equals == std::string::npos || end == entry.c_str() + equals + 1 || *end != '\0' ||
          !(rate > 0)) {
        std::fprintf(stderr,
                     "task_step_bench: NSR_MUJOCO_STEPS_PER_S: entry '%s' is not Task=steps_per_s "
                     "with a positive rate\n",
                     entry.c_str());
        std::exit(2);
      }
      result[entry.substr(0, equals)] = rate;
    }
    return result;
  }();
  return speeds;
}

// Adds MuJoCo's measured speed of task `id` and the ratio to it (`steps` per second), where
// MuJoCo was measured.
void add_mujoco_ratio(benchmark::State& state, const std::string& id, double steps) {
  const auto found = measured_mujoco_speeds().find(id);
  if (found == measured_mujoco_speeds().end()) return;
  state.counters["x_mujoco"] =
      benchmark::Counter(steps / found->second, benchmark::Counter::kIsRate);
  state.counters["mujoco_steps_per_s"] = found->second;
}

Eigen::Vector4d random_action(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  return {uniform(rng), uniform(rng), uniform(rng), uniform(rng)};
}

// One env step of `id`; every 50th iteration also resets. Rates are per wall-clock second, as
// the harness measures MuJoCo's (so measure on a quiet machine).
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
  state.counters["env_steps_per_s"] =
      benchmark::Counter(double(steps), benchmark::Counter::kIsRate);
  add_mujoco_ratio(state, id, double(steps));
}
BENCHMARK_CAPTURE(BM_TaskStep, FetchReach, std::string("FetchReach"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TaskStep, FetchReach_approximate, std::string("FetchReach"), false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TaskStep, FetchPush, std::string("FetchPush"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TaskStep, FetchPush_approximate, std::string("FetchPush"), false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TaskStep, FetchPickAndPlace, std::string("FetchPickAndPlace"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TaskStep, FetchPickAndPlace_approximate, std::string("FetchPickAndPlace"),
                  false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TaskStep, FetchSlide, std::string("FetchSlide"), true)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TaskStep, FetchSlide_approximate, std::string("FetchSlide"), false)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();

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
  add_mujoco_ratio(state, "FetchPush", steps);
}
BENCHMARK(BM_VectorPush2Envs)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(3.0)
    ->UseRealTime();

// The most that 2 threads can speed up a vector of 2 FetchPush envs stepped in lockstep: the two
// envs (seeded as VectorEnv seeds them, random actions, both reset every 50 steps) are stepped
// one after the other on this thread, each step and reset timed alone. Each vector step lasts
// as long as the slower of its two env steps, so the bound is (sum of all env steps' times) /
// (sum over vector steps of the slower one's), reported as `lockstep_bound` (2 only if every
// pair took equally long). The variation is the physics': contacts make some steps dearer.
void BM_LockstepBoundPush2Envs(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  std::unique_ptr<nsr::sim::FetchEnv> envs[2] = {nsr::sim::make_fetch_env("FetchPush"),
                                                 nsr::sim::make_fetch_env("FetchPush")};
  envs[0]->reset(1);
  envs[1]->reset(2);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::VectorXd action(4);
  double total_seconds = 0.0;   // every env step and reset, as one thread would take them
  double slower_seconds = 0.0;  // per vector step, the slower env's
  long iterations = 0;
  for (auto _ : state) {
    const bool reset = iterations > 0 && iterations % kEpisodeSteps == 0;
    double seconds[2];
    for (int i = 0; i < 2; ++i) {
      for (Eigen::Index k = 0; k < action.size(); ++k) action[k] = uniform(rng);
      const Clock::time_point start = Clock::now();
      if (reset) envs[i]->reset();
      envs[i]->step(action);
      seconds[i] = std::chrono::duration<double>(Clock::now() - start).count();
    }
    total_seconds += seconds[0] + seconds[1];
    slower_seconds += std::max(seconds[0], seconds[1]);
    ++iterations;
  }
  state.counters["lockstep_bound"] = slower_seconds > 0 ? total_seconds / slower_seconds : 0.0;
}
BENCHMARK(BM_LockstepBoundPush2Envs)->Unit(benchmark::kMicrosecond)->MinTime(3.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
