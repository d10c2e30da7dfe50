#pragma once
// The results of a finished (or running) training run for plots: which run it is (from its
// config.yaml) and its evaluations (from its progress.csv), read independently of the writer in
// progress_log.h: progress.csv columns are found by their header names, so their order and
// extra columns do not matter.
//
// From config.yaml (read with yaml-cpp; other keys are ignored):
//   method, task   required strings
//   name           optional (default: the name of the folder above the run folder)
//   seed           optional integer (default: k of a run folder named seed<k>; else an error)
// From progress.csv (header line of column names, then one row per cycle):
//   epoch, cycle, env_steps   required integers (cycle = the global cycle index, from 0)
//   success_rate              required column; an empty field is a cycle without evaluation
//   time_total_s              required number: the run's wall time so far
// Blank lines and "\r\n" line ends are accepted. A last line without a line break that has the
// wrong number of fields is what a writer killed (or still writing) leaves, and is ignored.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// One run
// ---------------------------------------------------------------------------------------------

// One evaluated row of progress.csv.
struct EvaluationPoint {
  std::int64_t epoch = 0;      // the cycle's epoch, from 0
  std::int64_t cycle = 0;      // the global cycle index, from 0
  std::int64_t env_steps = 0;  // training env steps so far
  double success_rate = 0.0;   // the evaluation's result
  double time_total_s = 0.0;   // the run's wall time when the row was written
};

// What a plot needs of one run folder.
struct RunResults {
  std::filesystem::path folder;              // the run folder (as found)
  std::string name;                          // experiment name
  std::string method;                        // the curve: `label` if set, else `method` (nsr)
  std::string task;                          // e.g. FetchPush
  std::int64_t seed = 0;                     // the run's seed
  std::vector<EvaluationPoint> evaluations;  // the evaluated rows, in file order
  std::optional<double> final_time_total_s;  // time_total_s of the last row (none: no rows)
};

// Reads `folder`/config.yaml and `folder`/progress.csv. Throws std::runtime_error with one
// line naming the file (and line, "FILE:LINE: what is wrong") when either is missing,
// unreadable or malformed.
RunResults read_run_results(const std::filesystem::path& folder);

// ---------------------------------------------------------------------------------------------
// Finding runs
// ---------------------------------------------------------------------------------------------

// Whether `folder` is a run folder: it holds both progress.csv and config.yaml.
bool is_run_folder(const std::filesystem::path& folder);

// The run folders at or below `root`: `root` itself when it is one, else every run folder in
// its subfolders, recursively (not looking inside run folders, not following symbolic links
// below `root`), sorted by path. Throws std::runtime_error when `root` is not a directory.
std::vector<std::filesystem::path> find_run_folders(const std::filesystem::path& root);

// ---------------------------------------------------------------------------------------------
// x axis
// ---------------------------------------------------------------------------------------------

// What the x axis of a learning curve counts.
enum class XAxis {
  kCycles,    // training cycles done: cycle + 1
  kEpochs,    // epochs done: epoch + 1 (one point per epoch, its last evaluation)
  kEnvSteps,  // training env steps so far: env_steps
};

// The learning curve of `run` against `axis`: increasing x values and their success rates.
// With several evaluations at the same x (kEpochs: FetchReach evaluates every cycle of its
// first epoch), the last one in the file is kept.
void learning_curve(const RunResults& run, XAxis axis, std::vector<std::int64_t>& x,
                    std::vector<double>& success_rate);

}  // namespace nsr::experiments
