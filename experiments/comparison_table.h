#pragma once
// The comparison tables of a campaign's figure (`nsr campaign collect`), computed from the
// collected run folders' progress.csv, config.yaml and metadata.yaml every time (nothing is
// cached), and written as markdown into results/README.md.
//
// Per task and curve (the runs' label, else method), at the epochs kTableEpochs (10, 20, 30,
// 40, 50), the epochs where the reference has a point, and the curve's last epoch, where the
// runs have them (epoch E = E epochs done: the last evaluation of the E-th epoch, as `nsr plot
// --x epochs`):
//   - the IQM of the seeds' success rates with its 95 % stratified-bootstrap interval
//     (experiments/statistics.h; the same numbers as `nsr plot --stat iqm --x epochs`) and the
//     number of seeds;
//   - the published point at that epoch (experiments/published_curves.h) and whether it lies
//     inside the interval (a point read off as a range: whether the range and the interval
//     overlap).
// And per curve: the wall-clock per run (the runs' final time_total_s: mean, min and max), the
// CPU models and commits the runs recorded (metadata.yaml), and the first epoch at which the
// IQM reaches 0.5 and 0.9, with the wall-clock then (the IQM of the seeds' time_total_s at that
// epoch's evaluation).

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiments/campaign.h"
#include "experiments/published_curves.h"
#include "experiments/statistics.h"

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// The numbers
// ---------------------------------------------------------------------------------------------

// The epochs every table shows where the runs have them.
inline constexpr std::array<std::int64_t, 5> kTableEpochs = {10, 20, 30, 40, 50};

// One row of the epoch table.
struct EpochComparison {
  std::string task;    // e.g. FetchPush
  std::string curve;   // label or method
  std::int64_t epoch;  // epochs done
  int n_seeds = 0;     // seeds with an evaluation at that epoch
  double iqm = 0.0;    // IQM of their success rates
  double low = 0.0;    // its 95 % stratified-bootstrap interval
  double high = 0.0;
  std::optional<PublishedPoint> reference;  // the published point at that epoch, if any
  std::optional<bool> inside;               // whether it lies in [low, high] (with a reference)
};

// When a curve's IQM first reached a success rate.
struct Milestone {
  std::int64_t epoch = 0;     // the first epoch with IQM >= the threshold
  double wall_clock_s = 0.0;  // IQM of the seeds' time_total_s at that epoch
};

// One curve's summary.
struct CurveSummary {
  std::string task;                   // e.g. FetchPush
  std::string curve;                  // label or method
  int runs = 0;                       // runs (seeds) of the curve
  std::optional<double> time_mean_s;  // final time_total_s over the runs: mean, min, max
  double time_min_s = 0.0;
  double time_max_s = 0.0;
  std::int64_t last_epoch = 0;       // the last epoch with an IQM
  std::optional<Milestone> half;     // IQM >= 0.5
  std::optional<Milestone> ninety;   // IQM >= 0.9
  std::vector<std::string> cpus;     // distinct "MODEL (N CPUs)" of the runs, in run order
  std::vector<std::string> commits;  // distinct short commits of the runs ("-dirty" appended)
};

// The tables of one figure.
struct FigureComparison {
  std::vector<CurveSummary> curves;     // by task, then curve
  std::vector<EpochComparison> epochs;  // by task, curve, epoch
};

// Computes the tables from the run folders `run_folders` (each with progress.csv and
// config.yaml; metadata.yaml optional) against `reference`. Throws std::runtime_error naming
// the file (and line) that is malformed.
FigureComparison compare_figure(const std::vector<std::filesystem::path>& run_folders,
                                PublishedSource reference, const BootstrapSettings& bootstrap);

// ---------------------------------------------------------------------------------------------
// The markdown
// ---------------------------------------------------------------------------------------------

// `seconds` for a reader: "42.0 s" (under 2 min), "6.7 min" (under 10 min), "57 min" (under
// 2 h) or "3.2 h".
std::string duration_text(double seconds);

// The section of one figure: a heading, `note` (a line, e.g. how many runs are collected),
// what it is (profile, reference), its plot (the image `image` relative to results/README.md,
// and the SVG beside it), the curve table and the epoch table. `comparison` empty: a line
// saying that no finished run is collected yet instead of the plot and tables.
std::string figure_markdown(const CampaignFigure& figure, const FigureComparison& comparison,
                            const std::string& image, const std::string& note);

// The headline table: every figure's FetchPush curves, with the epoch and wall-clock at which
// their IQM first reaches 0.9 (and 0.5). Empty when no figure has a FetchPush curve.
std::string push_headline_markdown(const std::vector<CampaignFigure>& figures,
                                   const std::vector<FigureComparison>& comparisons);

}  // namespace nsr::experiments
