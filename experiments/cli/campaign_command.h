#pragma once
// `nsr campaign run|status|collect [CAMPAIGN]`: a results campaign that outlasts sessions (the
// job list, experiments/campaign.h; by default the project's results/campaign.yaml).
//
//   nsr campaign run [CAMPAIGN] [--runs-dir DIR] [--jobs J]
//       runs the jobs in order, each config of a job as `nsr sweep` (finished runs skipped,
//       stopped or killed ones resumed from their checkpoints, so the same command continues a
//       campaign), J runs at a time (default 1). Meant to be started in the background:
//         setsid nohup nsr campaign run >> ~/nsr-campaign/campaign.log 2>&1 &
//       One campaign at a time per runs folder (experiments/campaign_lock.h). SIGINT or SIGTERM
//       stops it: the runs checkpoint and stop (exit 130); a campaign killed with SIGKILL has its
//       runs stopped the same way. A job whose runs fail does not stop the others (exit 1 at the
//       end).
//   nsr campaign status [CAMPAIGN] [--runs-dir DIR]
//       whether a campaign is running on the runs folder (and its pid), then every job's runs:
//       finished, in progress (epochs done of epochs) or not started, and the totals.
//   nsr campaign collect [CAMPAIGN] [--runs-dir DIR] [--results-dir DIR]
//       copies every finished run into DIR/<figure>/<name>/seed<k>/ (experiments/
//       campaign_collect.h), then for every figure of the job list with collected runs draws
//       DIR/<figure>/<figure>.png and .svg (`nsr plot --x epochs --stat iqm` of its runs, with
//       its tables <figure>.csv and <figure>_time.csv and the wall-clock bars <figure>_time.*),
//       and rewrites the generated section of DIR/README.md: the comparison tables
//       (experiments/comparison_table.h), recomputed from the copied CSVs. May run while a
//       campaign runs.
//
//   --runs-dir DIR     the runs folder: DIR, else $NSR_CAMPAIGN_DIR, else ~/nsr-campaign
//   --results-dir DIR  where collect copies to (default: the folder of CAMPAIGN, i.e. results/)
// Exit codes: 0 done, 1 a run failed or a file could not be written, 2 a bad command line or job
// list (one line naming the file, line and key), 130 stopped.

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// The arguments of `nsr campaign` as typed.
struct CampaignArguments {
  std::string action;       // run, status or collect: the subcommand given
  std::string file;         // CAMPAIGN (empty: the project's results/campaign.yaml)
  std::string runs_dir;     // --runs-dir (empty: $NSR_CAMPAIGN_DIR, else ~/nsr-campaign)
  std::string results_dir;  // --results-dir of collect (empty: the folder of CAMPAIGN)
  int jobs = 1;             // --jobs of run: runs at a time
  std::string program;      // --program PATH of run (hidden): the nsr the runs use (tests)
};

// Adds the `campaign` command and its `run`, `status` and `collect` subcommands to `app`,
// binding their options to `args` (which must outlive `app`).
CLI::App* add_campaign_command(CLI::App& app, CampaignArguments& args);

// Runs `nsr campaign` (see the file comment), printing its lines to `out` (the sweeps' failure
// lines and plot.py's messages to `err`). Throws UsageError for a bad command line,
// ConfigError (CampaignError) for a bad job list, std::runtime_error when a file cannot be read
// or written or another campaign holds the runs folder. Returns the exit code.
int run_campaign_command(const CampaignArguments& args, std::ostream& out, std::ostream& err);

}  // namespace nsr::cli
