#include "experiments/cli/eval_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <ostream>

#include "experiments/cli/arguments.h"
#include "experiments/experiment_config.h"
#include "experiments/trained_policy.h"
#include "rl/reset_with_rejection.h"
#include "sim/fetch_env.h"

namespace nsr::cli {

CLI::App* add_eval_command(CLI::App& app, EvalArguments& args) {
  CLI::App* eval = app.add_subcommand(
      "eval", "Success rate of a checkpoint's deterministic policy (prints success_rate: X)");
  eval->add_option("checkpoint", args.checkpoint, "a run's checkpoint.ckpt (or its run folder)")
      ->required();
  eval->add_option("--episodes", args.episodes, "episodes to run (default 100)");
  eval->add_option("--seed", args.seed, "episode e is reset with seed S + e (default 1000000)");
  return eval;
}

int run_eval_command(const EvalArguments& args, std::ostream& out) {
  const int episodes = parse_integer("--episodes", args.episodes, 1, 1000000);
  const long long seed = parse_integer("--seed", args.seed, 0, std::numeric_limits<int>::max());
  const experiments::TrainedPolicy policy = experiments::load_trained_policy(args.checkpoint);
  const experiments::ExperimentConfig& config = policy.config;
  rl::Trainer& trainer = *policy.trainer;

  std::unique_ptr<sim::FetchEnv> env = sim::make_fetch_env(config.task);
  Eigen::VectorXd action(env->spec().action_size);
  int successes = 0;
  for (int e = 0; e < episodes; ++e) {
    const rl::GoalObservation* observation =
        &rl::reset_with_rejection(*env, std::uint64_t(seed + e), config.reset_rejection);
    double success = 0.0;
    for (int t = 0; t < env->spec().max_episode_steps; ++t) {
      trainer.act(*observation, action);
      const rl::StepResult& result = env->step(action);
      observation = &result.observation;
      success = result.is_success;
    }
    if (success > 0.5) ++successes;
  }
  char line[64];
  std::snprintf(line, sizeof line, "success_rate: %.4f\n", double(successes) / episodes);
  out << line;
  return 0;
}

}  // namespace nsr::cli
