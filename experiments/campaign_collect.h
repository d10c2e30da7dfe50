#pragma once
// The collect step of a campaign (`nsr campaign collect`): the finished runs of the runs folder
// copied into the repository, and the generated part of results/README.md.
//
// A finished run <runs>/<figure>/<name>/seed<k>/ is copied to
// <results>/<figure>/<name>/seed<k>/ as
//   progress.csv, config.yaml, metadata.yaml   the run's own files, unchanged
//   train_log_tail.txt                         the last lines of its train.log
// and nothing else (no checkpoint, no TensorBoard files, no videos). Runs that are not finished
// are not copied, and nothing already under <results>/ is removed: the results of runs lost with
// an earlier machine stay. Every file is written atomically.
//
// results/README.md holds a generated section between the marker lines kGeneratedBegin and
// kGeneratedEnd; collect replaces what lies between them and leaves the rest of the file as
// it is (a missing file is created; a file without the markers gets the section at its end).

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/campaign.h"

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// Copying the finished runs
// ---------------------------------------------------------------------------------------------

// Lines of train.log that collect keeps.
inline constexpr int kCollectedLogLines = 20;

// The name of the copy of train.log's last lines.
inline constexpr const char* kCollectedLogName = "train_log_tail.txt";

// The files collect copies unchanged, in this order.
const std::vector<std::string>& collected_run_files();

// What collect did with one finished run.
struct CollectedRun {
  std::filesystem::path from;  // the run folder
  std::filesystem::path to;    // its copy under the results folder
  bool changed = false;        // the copy is new or differs from what was there
};

// <results>/<figure>/<name>/seed<k>/ of the run `point` of a job of `figure`.
std::filesystem::path collected_run_folder(const std::filesystem::path& results_folder,
                                           const std::string& figure, const SweepPoint& point);

// The last `count` lines of `text` (all of it when it has fewer), each ending in '\n'.
std::string last_lines(const std::string& text, int count);

// Copies every finished run of `planned` into `results_folder` (see the file comment), each run
// once, in plan order. Throws std::runtime_error naming the file that cannot be read or written.
std::vector<CollectedRun> collect_finished_runs(const std::vector<PlannedJob>& planned,
                                                const std::filesystem::path& results_folder);

// Whether <results>/<figure>/<name>/seed<k>/ already holds the whole run of `point` as this
// build would make it: its metadata.yaml records the simulator fingerprint `simulator`, its
// config.yaml has the point's settings (every key but runs_dir) and its progress.csv every
// epoch of them. `nsr campaign run` skips such a run where its runs folder lacks it (a new
// machine), so that no finished run of this simulator is run twice. Anything missing or
// unreadable there counts as "no".
bool collected_with_simulator(const std::filesystem::path& results_folder,
                              const std::string& figure, const SweepPoint& point,
                              const std::string& simulator);

// ---------------------------------------------------------------------------------------------
// The generated section of results/README.md
// ---------------------------------------------------------------------------------------------

// The marker lines around the generated section.
inline constexpr const char* kGeneratedBegin =
    "<!-- BEGIN nsr campaign collect: generated from the CSVs under results/; edits here are "
    "lost -->";
inline constexpr const char* kGeneratedEnd = "<!-- END nsr campaign collect -->";

// `readme_text` with the text between the markers replaced by `section` (markers added at the
// end when missing). Throws std::runtime_error naming `where` when only one marker is there or
// they are out of order.
std::string with_generated_section(const std::string& readme_text, const std::string& section,
                                   const std::string& where);

// Rewrites `readme` (atomically) with `section` between the markers.
void write_generated_section(const std::filesystem::path& readme, const std::string& section);

}  // namespace nsr::experiments
