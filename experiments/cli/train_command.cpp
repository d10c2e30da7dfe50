#include "experiments/cli/train_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <ostream>

#include "experiments/cli/arguments.h"
#include "experiments/cli/stop_on_interrupt.h"
#include "experiments/experiment_config.h"
#include "experiments/run_folder.h"
#include "experiments/training_run.h"
#include "io/atomic_file_writer.h"

#ifdef NSR_HAVE_MPI
#include "rl/mpi_reducer.h"
#include "rl/mpi_session.h"
#include "sim/simulator_fingerprint.h"
#endif

namespace nsr::cli {

namespace {

// ---------------------------------------------------------------------------------------------
// Display
// ---------------------------------------------------------------------------------------------

// "1h02m", "3m05s" or "12s".
std::string duration_text(double seconds) {
  const long s = long(seconds + 0.5);
  char text[32];
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%lds", s);
  }
  return text;
}

// The terminal's progress bar line (no line break): bar, cycles, last success, ETA.
std::string progress_bar(const experiments::RunProgress& p, std::int64_t first_cycle) {
  constexpr int kWidth = 30;
  const double fraction = double(p.cycles_done) / double(std::max<std::int64_t>(1, p.cycles_total));
  const int filled = int(fraction * kWidth);
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  const std::int64_t done_here = p.cycles_done - first_cycle;
  const double eta = done_here > 0
                         ? p.elapsed_s / double(done_here) * double(p.cycles_total - p.cycles_done)
                         : 0.0;
  char line[256];
  std::snprintf(
      line, sizeof line, "\r[%s] %3d%% epoch %d cycle %lld/%lld | success %s | ETA %s ",
      bar.c_str(), int(fraction * 100.0), p.report->epoch, static_cast<long long>(p.cycles_done),
      static_cast<long long>(p.cycles_total),
      p.last_success_rate < 0 ? "-" : std::to_string(p.last_success_rate).substr(0, 5).c_str(),
      duration_text(eta).c_str());
  return line;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

CLI::App* add_train_command(CLI::App& app, TrainArguments& args) {
  CLI::App* train =
      app.add_subcommand("train",
                         "Train DDPG+HER / NSR from a YAML config into runs/<name>/seed<k>/ "
                         "(nsr train CONFIG [key=value ...] or nsr train --resume RUN_DIR)");
  train->add_option("config_and_overrides", args.positional,
                    "CONFIG (a YAML file) then key=value overrides");
  train->add_option("--resume", args.resume, "continue the run in RUN_DIR from its checkpoint");
  train->add_flag("--quiet", args.quiet, "no progress output (train.log is still written)");
  train->add_flag("--any-simulator", args.any_simulator,
                  "with --resume: continue a run made with another simulator build (its "
                  "fingerprint in metadata.yaml differs: the run would mix two simulators)");
  return train;
}

int run_train_command(const TrainArguments& args, std::ostream& out, std::ostream& err) {
  // The config: a file and overrides, or a run folder's config and overrides.
  std::vector<std::string> overrides = args.positional;
  std::optional<experiments::RunFolder> folder;
  experiments::ExperimentConfig config;
  if (args.any_simulator && !args.resume) throw UsageError("--any-simulator needs --resume");
  if (args.resume) {
    folder.emplace(*args.resume);
    config = folder->load_config();
    // A run continues with the simulator it was made with, or not at all (unless asked).
    if (!args.any_simulator &&
        folder->made_with_another_simulator(sim::default_simulator_fingerprint()))
      throw std::runtime_error(
          folder->metadata_file().string() + ": the run was made with simulator " +
          folder->recorded_simulator() + ", this build's is " +
          sim::default_simulator_fingerprint() +
          " (the physics changed): resuming would mix the two; start the run again, or "
          "resume with --any-simulator");
    for (const std::string& text : overrides) {
      if (text.find('=') == std::string::npos)
        throw UsageError("with --resume only key=value overrides may follow, got '" + text + "'");
      experiments::apply_override(config, text);
    }
  } else {
    if (overrides.empty()) throw UsageError("a config file is needed (nsr train CONFIG)");
    const std::string config_path = overrides.front();
    overrides.erase(overrides.begin());
    config = experiments::load_experiment_config(config_path, overrides);
    folder.emplace(experiments::RunFolder::path_for(config));
  }

  // MPI when started by mpirun with more than one process.
  std::unique_ptr<rl::Reducer> reducer;
#ifdef NSR_HAVE_MPI
  std::unique_ptr<rl::MpiSession> mpi;
  const char* world_size = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (world_size && std::atoi(world_size) > 1) {
    mpi = std::make_unique<rl::MpiSession>();
    reducer = std::make_unique<rl::MpiReducer>();
  }
#endif
  const bool rank0 = !reducer || reducer->rank() == 0;

  experiments::TrainingRun run(config, *folder, args.resume.has_value(), reducer.get());
  // A resumed run's overrides (e.g. more epochs) become part of its config.
  if (args.resume && rank0 && !args.positional.empty())
    io::write_file_atomically(folder->config_file(), experiments::to_yaml(config));
  const bool show = rank0 && !args.quiet;
  if (show) out << run.banner() << '\n' << std::flush;

  StopOnInterrupt stop_on_interrupt;
  const std::int64_t first_cycle = run.trainer().cycles_done();
  const bool finished =
      run.run(StopOnInterrupt::requested(), [&](const experiments::RunProgress& p) {
        if (!show) return;
        if (args.interactive) {
          out << progress_bar(p, first_cycle) << std::flush;
        } else if (p.report->evaluated) {
          char line[256];
          std::snprintf(line, sizeof line,
                        "epoch %d cycle %d: success %.3f (%lld/%lld cycles, %s)\n", p.report->epoch,
                        p.report->cycle, p.report->success_rate,
                        static_cast<long long>(p.cycles_done),
                        static_cast<long long>(p.cycles_total), duration_text(p.elapsed_s).c_str());
          out << line << std::flush;
        }
      });
  if (show && args.interactive) out << '\n';
  if (!finished) {
    if (rank0)
      err << "nsr train: stopped after a checkpoint; continue with nsr train --resume "
          << folder->path().string() << '\n';
    return kInterruptedExitCode;
  }
  if (show) out << "run finished: " << folder->path().string() << '\n';
  return 0;
}

}  // namespace nsr::cli
