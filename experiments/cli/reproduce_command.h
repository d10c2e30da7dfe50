#pragma once
// `nsr reproduce FIGURE [--profile smoke|quick|paper] [--jobs J] [--runs-dir DIR] [--out FILE]`:
// runs the sweep of one of the NSR paper's figures and plots it.
//
//   FIGURE    fig3 (Reach, Push, PickAndPlace: DDPG-HER vs NSR), fig4 (Push: NSR vs DDPG-HER vs
//             DDPG-HER with 3x the updates, success and wall time), fig5 (NSR vs mean weights vs
//             random weights), reuse (PickAndPlace with 1x, 2x, 3x, 5x updates): the folders of
//             run configs under experiments/paper/
//   --profile smoke (CI: seconds per run), quick (a workstation afternoon), paper (the reference
//             setup: 8 workers, 50 epochs x 50 cycles x 40 updates, 5 seeds); the profile files
//             are experiments/paper/profiles/<profile>.yaml: `seeds: N` and overrides
//   --runs-dir runs go to DIR/<profile>/<name>/seed<k> (default DIR = runs)
//   --out     the figure (default figures/<FIGURE>_<profile>.png); `nsr plot` writes the tidy
//             tables <stem>.csv and <stem>_time.csv and the bar chart <stem>_time.<ext> beside it
//   --jobs    runs at a time (default 1)
// Each config's sweep is `nsr sweep CONFIG --seeds 0-(N-1)` with the profile's overrides, so a
// reproduction stopped half-way continues where it stopped when started again.

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// The arguments of `nsr reproduce` as typed.
struct ReproduceArguments {
  std::string figure;             // fig3, fig4, fig5 or reuse
  std::string profile = "smoke";  // --profile
  std::string runs_dir = "runs";  // --runs-dir
  std::string out;                // --out (empty: figures/<figure>_<profile>.png)
  int jobs = 1;                   // --jobs
  std::string program;            // --program PATH (hidden): the nsr the runs use (tests)
};

// Adds the `reproduce` subcommand to `app`, binding its options to `args`.
CLI::App* add_reproduce_command(CLI::App& app, ReproduceArguments& args);

// Runs `nsr reproduce`. Throws UsageError for an unknown figure or profile; returns the sweep's
// exit code when a run failed or was stopped, else the plot's (0).
int run_reproduce_command(const ReproduceArguments& args, std::ostream& out, std::ostream& err);

}  // namespace nsr::cli
