#pragma once
// `nsr plot`: the NSR paper's figures from run folders: success rate against training cycles
// (or epochs, or env steps), one subplot per task, one line per method with a shaded band over
// seeds, plus a bar chart of each method's wall-clock time.
//
//   nsr plot RUN_DIRS... --out FILE.(png|pdf|svg) [--x cycles|epochs|env_steps]
//            [--stat mean|iqm] [--bootstrap N] [--seed S]
//
// RUN_DIRS are run folders (runs/<name>/seed<k>/, holding progress.csv and config.yaml) or
// folders searched recursively for them. Runs are grouped by (task, method) from their
// config.yaml. At every x where some seed of a group evaluated, the seeds that did are
// summarised (experiments/statistics.h): --stat mean (default): mean, band mean -/+ sample std;
// --stat iqm: interquartile mean, band its 95 % stratified percentile-bootstrap interval (N
// resamples, default 2000, seeded with S, default 0). The x values (experiments/run_results.h):
// cycles = cycle + 1 (cycles done), epochs = epoch + 1 (epochs done), env_steps as logged.
//
// Files written (FILE = <stem>.<ext>):
//   <stem>.<ext>         the learning curves
//   <stem>_time.<ext>    the wall-clock bar chart (final time_total_s, mean -/+ std over seeds)
//   <stem>.csv           the tidy curve table: task,method,x,value,low,high,n_seeds
//   <stem>_time.csv      the tidy time table: task,method,time_s_mean,time_s_std,n_seeds
// The figures are drawn by experiments/plot.py (python3 with matplotlib, Agg backend) from the
// two tables. Every file is first written under a temporary name next to its target and all are
// renamed into place only once everything succeeded, so a failure leaves existing outputs
// untouched.
//
// The Python interpreter: $NSR_PYTHON when set; otherwise the first of `python3` (on PATH) and
// /usr/bin/python3 that can import matplotlib (Debian's python3-matplotlib serves only the
// system interpreter, which a pyenv or conda python3 on PATH may shadow).

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// ---------------------------------------------------------------------------------------------
// Arguments
// ---------------------------------------------------------------------------------------------

// The option values of `nsr plot` as typed on the command line; checked by run_plot_command.
// An empty optional is an option that was not given.
struct PlotArguments {
  std::vector<std::string> run_dirs;     // RUN_DIRS... (run folders or folders holding them)
  std::string out;                       // --out FILE.(png|pdf|svg)
  std::string x = "cycles";              // --x cycles|epochs|env_steps
  std::string stat = "mean";             // --stat mean|iqm
  std::optional<std::string> bootstrap;  // --bootstrap N (--stat iqm only; default 2000)
  std::optional<std::string> seed;       // --seed S (--stat iqm only; default 0)
};

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

// Default and largest accepted --bootstrap.
inline constexpr int kDefaultBootstrapResamples = 2000;
inline constexpr int kMaxBootstrapResamples = 1000000;

// The header line of the tidy curve table (without the line break).
inline constexpr const char* kPlotCurvesCsvHeader = "task,method,x,value,low,high,n_seeds";
// The header line of the tidy time table (without the line break).
inline constexpr const char* kPlotTimeCsvHeader = "task,method,time_s_mean,time_s_std,n_seeds";

// The message of the error raised when no Python interpreter can import matplotlib.
inline constexpr const char* kPlotNeedsMatplotlibMessage =
    "python3 with matplotlib is needed (apt-get install python3-matplotlib)";

// Adds the `plot` subcommand to `app`, binding its options to `args` (which must outlive
// `app`).
CLI::App* add_plot_command(CLI::App& app, PlotArguments& args);

// Runs `nsr plot` (see the file comment). Prints one line per (task, method) group ("TASK
// METHOD: R runs, P points") and then "wrote PATH" for each of the four files to `out`;
// forwards plot.py's own messages to `err`. Throws UsageError on bad options or RUN_DIRS that
// hold no run, and std::runtime_error (one line, naming the file and line for a malformed
// progress.csv or config.yaml) on failure, e.g. kPlotNeedsMatplotlibMessage. Returns 0.
int run_plot_command(const PlotArguments& args, std::ostream& out, std::ostream& err);

}  // namespace nsr::cli
