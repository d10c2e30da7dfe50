#pragma once
// A results campaign (`nsr campaign`, experiments/cli/campaign_command): a job list file,
// committed as results/campaign.yaml, whose jobs `nsr campaign run` runs in order through the
// sweep machinery into a runs folder outside the checkout, `nsr campaign status` reports on and
// `nsr campaign collect` copies into results/ (experiments/campaign_collect.h).
//
// The job list file:
//
//   jobs:
//     - figure: push_tianhongdai       # required: the results' name (a folder name): the runs go
//                                      # to <runs>/<figure>/<name>/seed<k>/, the finished ones
//                                      # are collected into results/<figure>/<name>/seed<k>/
//       configs: [experiments/paper/fig3/push_ddpg_her.yaml]
//                                      # config files or folders of them (every *.yaml), relative
//                                      # to the project; default experiments/paper/<figure>/
//       profile: paper                 # required: experiments/paper/profiles/<profile>.yaml,
//                                      # whose keys are overrides (its `seeds` is not used)
//       seeds: 0-2                     # required: as `nsr sweep --seeds` (0-2, 3,4, 7)
//       overrides: {rollouts_per_worker: 2, epochs: 20}
//                                      # optional: config keys applied after the profile's
//       reference: tianhongdai         # optional: the published curves of the results tables:
//                                      # nsr (default), tianhongdai or none
//
// Each config of a job is one sweep: `nsr sweep CONFIG --seeds SEEDS <profile keys> <overrides>
// runs_dir=<runs>/<figure>`. Jobs of the same figure share its results and plot, so they must
// name the same profile and reference; two jobs may list the same run (it runs once) but not
// with different settings. Every job is checked, and every run's config loaded, before
// anything runs. Errors are one line "FILE:LINE: what is wrong".

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/experiment_config.h"
#include "experiments/published_curves.h"
#include "experiments/sweep.h"

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

// A job list that cannot be read or planned; what() is one line "FILE:LINE: ...". A config
// error (the command line reports it with exit code 2, as a malformed config).
class CampaignError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

// ---------------------------------------------------------------------------------------------
// The job list
// ---------------------------------------------------------------------------------------------

// One job of the list.
struct CampaignJob {
  int line = 0;                                // its line in the file (1-based)
  std::string figure;                          // the results' name
  std::vector<std::filesystem::path> configs;  // the config files, in order
  std::string profile;                         // the profile's name
  std::string seeds;                           // the seed spec as written
  std::vector<std::string> overrides;          // the profile's keys, then the job's ("key=value")
  PublishedSource reference = PublishedSource::kNsr;  // the published curves of its tables
};

// A job list file.
struct Campaign {
  std::filesystem::path file;     // where it was read from
  std::vector<CampaignJob> jobs;  // in file order, at least one
};

// A figure of the campaign: the jobs' results of one name.
struct CampaignFigure {
  std::string name;                                   // results/<name>/
  std::string profile;                                // its jobs' profile
  PublishedSource reference = PublishedSource::kNsr;  // its jobs' reference
};

// Reads the job list `file`; relative config paths are taken from `project_folder`. Throws
// CampaignError "FILE:LINE: ..." for malformed YAML, unknown or missing keys, bad values, a
// missing config or profile, and jobs of one figure with different profiles or references.
Campaign load_campaign(const std::filesystem::path& file,
                       const std::filesystem::path& project_folder);

// The campaign's figures, each once, in the order of their first job.
std::vector<CampaignFigure> campaign_figures(const Campaign& campaign);

// ---------------------------------------------------------------------------------------------
// The runs
// ---------------------------------------------------------------------------------------------

// One config of a job as a sweep: what `nsr sweep` is given, and its runs.
struct CampaignSweep {
  std::filesystem::path config;        // CONFIG
  std::vector<std::string> overrides;  // the job's overrides, then runs_dir=<runs>/<figure>
  std::string seeds;                   // --seeds
  std::vector<SweepPoint> points;      // its runs, in seed order
};

// A job with its sweeps.
struct PlannedJob {
  CampaignJob job;                    // the job as read
  std::vector<CampaignSweep> sweeps;  // one per config, in order
};

// Plans every job with its runs under `runs_folder` (made absolute), loading every run's
// config. Throws CampaignError "FILE:LINE: job N (figure): ..." for a config or override that
// does not load, and when two jobs give one run folder different settings.
std::vector<PlannedJob> plan_campaign(const Campaign& campaign,
                                      const std::filesystem::path& runs_folder);

// Where a run stands.
enum class CampaignRunState {
  kFinished,    // its `finished` marker is there
  kInProgress,  // it has a config.yaml but is not finished (running, stopped or killed)
  kNotStarted,  // no run there yet
  kInResults,   // not finished there, but results/ holds it whole from this build's simulator
                // (collected_with_simulator; `nsr campaign status` tells, run skips it)
};

// A run's state and how far it got.
struct CampaignRunStatus {
  CampaignRunState state = CampaignRunState::kNotStarted;  // where it stands
  std::int64_t epochs_done = 0;                            // complete epochs in its progress.csv
  std::int64_t epochs = 0;                                 // epochs of its config
  std::optional<double> time_total_s;                      // its wall time so far (none: no row)
};

// The state of the run of `point` (reading its progress.csv; an unreadable one counts as no
// rows).
CampaignRunStatus campaign_run_status(const SweepPoint& point);

}  // namespace nsr::experiments
