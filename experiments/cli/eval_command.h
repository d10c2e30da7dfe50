#pragma once
// `nsr eval CHECKPOINT [--episodes N] [--seed S]`: the success rate of a checkpoint's
// deterministic actor on its run's task (episode e reset with seed S + e, the run's reset
// rejection applied, success at the last step), printed as `success_rate: X`.

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// The arguments of `nsr eval` as typed.
struct EvalArguments {
  std::string checkpoint;        // a checkpoint file in a run folder (or the run folder)
  std::string episodes = "100";  // --episodes N
  std::string seed = "1000000";  // --seed S (apart from the training seeds by default)
};

// Adds the `eval` subcommand to `app`, binding its options to `args`.
CLI::App* add_eval_command(CLI::App& app, EvalArguments& args);

// Runs `nsr eval`. Throws UsageError on bad values, ConfigError or std::runtime_error when the
// run folder's config or the checkpoint cannot be used. Returns 0.
int run_eval_command(const EvalArguments& args, std::ostream& out);

}  // namespace nsr::cli
