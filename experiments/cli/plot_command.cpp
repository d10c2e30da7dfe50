// `nsr plot`: learning-curve and wall-clock figures from run folders (see plot_command.h).

#include "experiments/cli/plot_command.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>
#include <set>
#include <stdexcept>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "experiments/cli/arguments.h"
#include "experiments/run_results.h"
#include "experiments/statistics.h"
#include "io/atomic_file_writer.h"
#include "sim/data_directory.h"

extern char** environ;

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;
using experiments::AggregatePoint;
using experiments::RunResults;
using experiments::XAxis;

// ---------------------------------------------------------------------------------------------
// Checked arguments
// ---------------------------------------------------------------------------------------------

// The figure formats by file extension.
const std::vector<std::string>& figure_extensions() {
  static const std::vector<std::string> extensions{".png", ".pdf", ".svg"};
  return extensions;
}

// The checked options of one `nsr plot`.
struct PlotSettings {
  fs::path figure;                             // --out
  XAxis axis = XAxis::kCycles;                 // --x
  std::string axis_name = "cycles";            // --x as typed
  experiments::AggregationSettings aggregate;  // --stat, --bootstrap, --seed
  std::string stat_name = "mean";              // --stat as typed
};

// The options of `args`, checked; throws UsageError.
PlotSettings check_arguments(const PlotArguments& args) {
  PlotSettings settings;
  if (args.out.empty()) throw UsageError("--out: a figure file name is needed");
  settings.figure = args.out;
  const std::string extension = settings.figure.extension().string();
  bool known = false;
  for (const std::string& candidate : figure_extensions()) known = known || candidate == extension;
  if (!known || settings.figure.stem().empty()) {
    throw UsageError("--out: expected a file name ending in .png, .pdf or .svg, got '" + args.out +
                     "'");
  }

  settings.axis_name = args.x;
  if (args.x == "cycles") {
    settings.axis = XAxis::kCycles;
  } else if (args.x == "epochs") {
    settings.axis = XAxis::kEpochs;
  } else if (args.x == "env_steps") {
    settings.axis = XAxis::kEnvSteps;
  } else {
    throw UsageError("--x: expected cycles, epochs or env_steps, got '" + args.x + "'");
  }

  settings.stat_name = args.stat;
  if (args.stat == "mean") {
    settings.aggregate.statistic = experiments::SeedStatistic::kMeanStd;
    if (args.bootstrap || args.seed) {
      throw UsageError(std::string(args.bootstrap ? "--bootstrap" : "--seed") +
                       " applies only to --stat iqm (--stat mean draws mean -/+ std)");
    }
  } else if (args.stat == "iqm") {
    settings.aggregate.statistic = experiments::SeedStatistic::kIqmBootstrap;
    settings.aggregate.bootstrap.resamples =
        args.bootstrap ? parse_integer("--bootstrap", *args.bootstrap, 1, kMaxBootstrapResamples)
                       : kDefaultBootstrapResamples;
    settings.aggregate.bootstrap.seed =
        args.seed ? static_cast<std::uint64_t>(parse_integer("--seed", *args.seed, 0, INT_MAX)) : 0;
  } else {
    throw UsageError("--stat: expected mean or iqm, got '" + args.stat + "'");
  }

  if (args.run_dirs.empty()) throw UsageError("no RUN_DIRS given");
  return settings;
}

// ---------------------------------------------------------------------------------------------
// Runs
// ---------------------------------------------------------------------------------------------

// The run folders at or below every RUN_DIR, each once, in order; throws UsageError for a
// RUN_DIR that is not a directory or holds no run.
std::vector<fs::path> collect_run_folders(const std::vector<std::string>& run_dirs) {
  std::vector<fs::path> folders;
  std::set<fs::path> seen;
  for (const std::string& run_dir : run_dirs) {
    std::error_code ec;
    if (!fs::is_directory(run_dir, ec)) {
      throw UsageError("RUN_DIR '" + run_dir + "': no such directory");
    }
    const std::vector<fs::path> found = experiments::find_run_folders(run_dir);
    if (found.empty()) {
      throw UsageError("RUN_DIR '" + run_dir +
                       "' holds no run (no folder with progress.csv and config.yaml)");
    }
    for (const fs::path& folder : found) {
      const fs::path key = fs::weakly_canonical(folder, ec);
      if (seen.insert(ec ? folder : key).second) folders.push_back(folder);
    }
  }
  return folders;
}

// Warns on `err` about runs of the same task, method and seed (counted as separate seeds).
void warn_about_repeated_seeds(const std::vector<RunResults>& runs, std::ostream& err) {
  std::map<std::tuple<std::string, std::string, std::int64_t>, const RunResults*> first;
  for (const RunResults& run : runs) {
    const auto [it, inserted] = first.emplace(std::tuple(run.task, run.method, run.seed), &run);
    if (!inserted) {
      err << "nsr plot: warning: '" << it->second->folder.string() << "' and '"
          << run.folder.string() << "' are both " << run.task << " " << run.method << " seed "
          << run.seed << "; both count as seeds\n";
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Tables
// ---------------------------------------------------------------------------------------------

// The final wall time over the seeds of one (task, method).
struct TimeRow {
  std::string task;  // the group
  std::string method;
  double mean_s = 0.0;  // mean of the runs' final time_total_s
  double std_s = 0.0;   // their sample std
  int n_seeds = 0;      // runs with at least one progress row
};

// The time rows of `runs`, sorted by task and method (groups without any progress row are
// left out).
std::vector<TimeRow> time_rows(const std::vector<RunResults>& runs) {
  std::map<std::pair<std::string, std::string>, std::vector<double>> times;
  for (const RunResults& run : runs) {
    if (run.final_time_total_s) times[{run.task, run.method}].push_back(*run.final_time_total_s);
  }
  std::vector<TimeRow> rows;
  for (const auto& [key, values] : times) {
    rows.push_back({key.first, key.second, experiments::mean(values),
                    experiments::sample_std(values), static_cast<int>(values.size())});
  }
  return rows;
}

// `text` as a CSV field (quoted when it holds a comma, quote or line break).
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

// `value` in the shortest form that reads back to the same double.
std::string csv_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// ---------------------------------------------------------------------------------------------
// Staged outputs
// ---------------------------------------------------------------------------------------------

// Throws std::runtime_error naming the target unless `writer` (plot.py, writing by name)
// wrote something into the temporary file of `output`.
void require_written(const io::AtomicFileWriter& output, const std::string& writer) {
  std::error_code ec;
  const fs::path& temporary = output.temporary_path();
  if (!fs::is_regular_file(temporary, ec) || fs::file_size(temporary, ec) == 0 || ec) {
    throw std::runtime_error(writer + " did not write '" + output.target_path().string() + "'");
  }
}

// The four outputs of one `nsr plot`, each written under a temporary name beside it (with its
// extension, so that plot.py's matplotlib picks the figure's format from the name) and renamed
// into place together at the end (io/atomic_file_writer.h).
struct PlotOutputs {
  std::unique_ptr<io::AtomicFileWriter> figure;       // <stem>.<ext>
  std::unique_ptr<io::AtomicFileWriter> time_figure;  // <stem>_time.<ext>
  std::unique_ptr<io::AtomicFileWriter> curves_csv;   // <stem>.csv
  std::unique_ptr<io::AtomicFileWriter> time_csv;     // <stem>_time.csv
};

// The outputs next to `figure`.
PlotOutputs stage_outputs(const fs::path& figure) {
  const fs::path stem = figure.parent_path() / figure.stem();
  const std::string extension = figure.extension().string();
  PlotOutputs outputs;
  outputs.figure = std::make_unique<io::AtomicFileWriter>(figure);
  outputs.time_figure = std::make_unique<io::AtomicFileWriter>(stem.string() + "_time" + extension);
  outputs.curves_csv = std::make_unique<io::AtomicFileWriter>(stem.string() + ".csv");
  outputs.time_csv = std::make_unique<io::AtomicFileWriter>(stem.string() + "_time.csv");
  return outputs;
}

// ---------------------------------------------------------------------------------------------
// Python
// ---------------------------------------------------------------------------------------------

// What a child process did.
struct ProcessResult {
  bool started = false;  // false: the program could not be run (e.g. not found)
  int exit_code = -1;    // its exit status (128 + signal when killed)
  std::string output;    // its standard output and error, interleaved
};

// Runs `argv` (argv[0] looked up on PATH) with standard input from /dev/null, capturing its
// standard output and error. No shell is involved, so arguments need no quoting.
ProcessResult run_process(const std::vector<std::string>& argv) {
  ProcessResult result;
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return result;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);

  std::vector<std::string> storage = argv;
  std::vector<char*> pointers;
  for (std::string& arg : storage) pointers.push_back(arg.data());
  pointers.push_back(nullptr);
  pid_t pid = 0;
  const int spawn_error =
      ::posix_spawnp(&pid, pointers[0], &actions, nullptr, pointers.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (spawn_error != 0) {
    ::close(pipe_fds[0]);
    return result;
  }

  char buffer[4096];
  while (true) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      result.output.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return result;
  }
  result.started = true;
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.exit_code = 128 + WTERMSIG(status);
  }
  // posix_spawnp reports a missing program itself; a shell-less 127 means the same.
  if (result.exit_code == 127) result.started = false;
  return result;
}

// The Python interpreter that can import matplotlib (see plot_command.h); throws
// std::runtime_error with kPlotNeedsMatplotlibMessage when there is none. An interpreter found
// is remembered for the process (per value of NSR_PYTHON), so repeated plots probe once.
std::string find_python() {
  static std::mutex mutex;
  static std::map<std::string, std::string> found;  // NSR_PYTHON ("" when unset) -> python
  const char* chosen = std::getenv("NSR_PYTHON");
  const std::string key = chosen ? chosen : "";
  const std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = found.find(key); it != found.end()) return it->second;

  const std::vector<std::string> candidates =
      key.empty() ? std::vector<std::string>{"python3", "/usr/bin/python3"}
                  : std::vector<std::string>{key};
  for (const std::string& python : candidates) {
    const ProcessResult probe = run_process({python, "-c", "import matplotlib"});
    if (probe.started && probe.exit_code == 0) return found[key] = python;
  }
  std::string message = kPlotNeedsMatplotlibMessage;
  if (!key.empty()) message += "; NSR_PYTHON='" + key + "' cannot import it";
  throw std::runtime_error(message);
}

// The last non-blank line of `text` (for a one-line error), or empty.
std::string last_line(const std::string& text) {
  std::size_t end = text.size();
  while (end > 0) {
    const std::size_t start = text.rfind('\n', end - 1);
    const std::size_t from = start == std::string::npos ? 0 : start + 1;
    std::string line = text.substr(from, end - from);
    if (line.find_first_not_of(" \t\r") != std::string::npos) return line;
    if (start == std::string::npos) break;
    end = start;
  }
  return {};
}

// The plot script of the project (in its data folder).
fs::path plot_script() { return sim::data_directory() / "experiments" / "plot.py"; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

CLI::App* add_plot_command(CLI::App& app, PlotArguments& args) {
  CLI::App* plot = app.add_subcommand(
      "plot",
      "Plot success rate over seeds per task and method (mean -/+ std or IQM with a bootstrap "
      "CI), plus wall-clock time; writes FILE, <stem>_time.<ext>, <stem>.csv, <stem>_time.csv");
  plot->add_option("RUN_DIRS", args.run_dirs,
                   "Run folders (runs/<name>/seed<k>) or folders searched recursively for them")
      ->type_name("RUN_DIR")
      ->required();
  plot->add_option("--out", args.out, "Figure to write: a .png, .pdf or .svg file")
      ->type_name("FILE")
      ->required();
  plot->add_option("--x", args.x, "x axis: cycles (cycles done), epochs (epochs done) or env_steps")
      ->type_name("AXIS")
      ->capture_default_str();
  plot->add_option("--stat", args.stat,
                   "mean (band: mean -/+ sample std) or iqm (band: 95% stratified bootstrap CI)")
      ->type_name("STAT")
      ->capture_default_str();
  plot->add_option("--bootstrap", args.bootstrap,
                   "Bootstrap resamples per point (--stat iqm; default 2000)")
      ->type_name("N");
  plot->add_option("--seed", args.seed, "Seed of the bootstrap (--stat iqm; default 0)")
      ->type_name("S");
  return plot;
}

int run_plot_command(const PlotArguments& args, std::ostream& out, std::ostream& err) {
  // Check every option and read every run before writing anything.
  const PlotSettings settings = check_arguments(args);
  const std::vector<fs::path> folders = collect_run_folders(args.run_dirs);
  std::vector<RunResults> runs;
  for (const fs::path& folder : folders) runs.push_back(experiments::read_run_results(folder));
  warn_about_repeated_seeds(runs, err);

  // The tidy tables.
  std::vector<experiments::SeedCurve> curves;
  for (const RunResults& run : runs) {
    experiments::SeedCurve curve{run.task, run.method, {}, {}};
    experiments::learning_curve(run, settings.axis, curve.x, curve.value);
    curves.push_back(std::move(curve));
  }
  const std::vector<AggregatePoint> points =
      experiments::aggregate_curves(curves, settings.aggregate);
  if (points.empty()) {
    throw std::runtime_error(
        "no run has an evaluation yet (success_rate is empty in every row of " +
        std::to_string(runs.size()) + " progress.csv files)");
  }
  const std::vector<TimeRow> times = time_rows(runs);

  std::string curves_text = std::string(kPlotCurvesCsvHeader) + "\n";
  for (const AggregatePoint& point : points) {
    curves_text += csv_field(point.task) + "," + csv_field(point.method) + "," +
                   std::to_string(point.x) + "," + csv_number(point.value) + "," +
                   csv_number(point.low) + "," + csv_number(point.high) + "," +
                   std::to_string(point.n_seeds) + "\n";
  }
  std::string times_text = std::string(kPlotTimeCsvHeader) + "\n";
  for (const TimeRow& row : times) {
    times_text += csv_field(row.task) + "," + csv_field(row.method) + "," + csv_number(row.mean_s) +
                  "," + csv_number(row.std_s) + "," + std::to_string(row.n_seeds) + "\n";
  }

  // Everything under temporary names first; the figures from plot.py.
  PlotOutputs outputs = stage_outputs(settings.figure);
  // The tables into their temporary files, flushed there for plot.py to read.
  outputs.curves_csv->stream() << curves_text;
  outputs.curves_csv->flush();
  outputs.time_csv->stream() << times_text;
  outputs.time_csv->flush();
  const fs::path script = plot_script();
  std::error_code ec;
  if (!fs::is_regular_file(script, ec)) {
    throw std::runtime_error("the plot script '" + script.string() + "' is missing");
  }
  const std::string python = find_python();
  const ProcessResult plot = run_process({
      python,
      script.string(),
      "--curves",
      outputs.curves_csv->temporary_path().string(),
      "--times",
      outputs.time_csv->temporary_path().string(),
      "--out",
      outputs.figure->temporary_path().string(),
      "--time-out",
      outputs.time_figure->temporary_path().string(),
      "--x",
      settings.axis_name,
      "--stat",
      settings.stat_name,
  });
  err << plot.output << std::flush;
  if (!plot.started) throw std::runtime_error("cannot run '" + python + "'");
  if (plot.exit_code != 0) {
    const std::string reason = last_line(plot.output);
    throw std::runtime_error("experiments/plot.py failed with exit code " +
                             std::to_string(plot.exit_code) +
                             (reason.empty() ? std::string() : ": " + reason));
  }
  require_written(*outputs.figure, "experiments/plot.py");
  require_written(*outputs.time_figure, "experiments/plot.py");

  // All done: into place.
  for (io::AtomicFileWriter* output : {outputs.figure.get(), outputs.time_figure.get(),
                                       outputs.curves_csv.get(), outputs.time_csv.get()}) {
    output->commit();
  }

  std::map<std::pair<std::string, std::string>, std::pair<int, int>> summary;  // runs, points
  for (const RunResults& run : runs) ++summary[{run.task, run.method}].first;
  for (const AggregatePoint& point : points) ++summary[{point.task, point.method}].second;
  for (const auto& [group, counts] : summary) {
    out << group.first << " " << group.second << ": " << counts.first << " runs, " << counts.second
        << " points\n";
  }
  for (const io::AtomicFileWriter* output : {outputs.figure.get(), outputs.time_figure.get(),
                                             outputs.curves_csv.get(), outputs.time_csv.get()}) {
    out << "wrote " << output->target_path().string() << '\n';
  }
  return 0;
}

}  // namespace nsr::cli
