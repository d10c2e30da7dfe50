#pragma once
// `nsr train CONFIG [key=value ...]` and `nsr train --resume RUN_DIR [key=value ...]`: runs an
// experiment into its run folder (experiments/training_run). On a terminal it shows a progress
// bar with the ETA and the last success rate, otherwise one line per evaluation. Ctrl-C stops
// after the current cycle, once a checkpoint is written (exit code 130). Under mpirun each rank
// runs its share of the workers and rank 0 writes the logs.

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// The arguments of `nsr train` as typed.
struct TrainArguments {
  std::vector<std::string> positional;  // CONFIG then overrides, or only overrides with --resume
  std::optional<std::string> resume;    // --resume RUN_DIR
  bool quiet = false;                   // --quiet: no progress output (the log is still written)
  bool any_simulator = false;           // --any-simulator: resume a run of another simulator build
  bool interactive = false;             // set by the app: stdout is a terminal
};

// Exit code of a run stopped by Ctrl-C (after its checkpoint).
inline constexpr int kInterruptedExitCode = 130;

// Adds the `train` subcommand to `app`, binding its options to `args`.
CLI::App* add_train_command(CLI::App& app, TrainArguments& args);

// Runs `nsr train`. Throws UsageError on a bad command line, ConfigError on a bad config and
// std::runtime_error when the run cannot start or continue. Returns 0 when the run finished,
// kInterruptedExitCode when Ctrl-C stopped it.
int run_train_command(const TrainArguments& args, std::ostream& out, std::ostream& err);

}  // namespace nsr::cli
