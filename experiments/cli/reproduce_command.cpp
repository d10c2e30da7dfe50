#include "experiments/cli/reproduce_command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <ostream>

#include "experiments/cli/arguments.h"
#include "experiments/cli/plot_command.h"
#include "experiments/cli/sweep_command.h"
#include "experiments/experiment_config.h"
#include "experiments/paper_profile.h"
#include "experiments/run_folder.h"

namespace nsr::cli {

namespace {

namespace fs = std::filesystem;

// "a, b, c".
std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

}  // namespace

CLI::App* add_reproduce_command(CLI::App& app, ReproduceArguments& args) {
  CLI::App* reproduce = app.add_subcommand(
      "reproduce", "Run the sweep of one of the NSR paper's figures and plot it");
  reproduce->add_option("figure", args.figure, "fig3, fig4, fig5 or reuse")->required();
  reproduce->add_option("--profile", args.profile, "smoke, quick or paper (default smoke)");
  reproduce->add_option("--runs-dir", args.runs_dir, "runs go to DIR/<profile>/ (default runs)");
  reproduce->add_option("--out", args.out, "the figure (default figures/<figure>_<profile>.png)");
  reproduce->add_option("--jobs", args.jobs, "runs at a time (default 1)");
  reproduce->add_option("--program", args.program)->group("");  // hidden: for the tests
  return reproduce;
}

int run_reproduce_command(const ReproduceArguments& args, std::ostream& out, std::ostream& err) {
  const fs::path figure_folder = experiments::paper_folder() / args.figure;
  if (args.figure.empty() || args.figure.find('/') != std::string::npos ||
      !fs::is_directory(figure_folder) || args.figure == "profiles")
    throw UsageError("unknown figure '" + args.figure +
                     "' (known: " + joined(experiments::paper_names(false)) + ")");
  const fs::path profile_file = experiments::paper_profile_file(args.profile);
  if (profile_file.empty())
    throw UsageError("unknown profile '" + args.profile +
                     "' (known: " + joined(experiments::paper_names(true)) + ")");
  if (args.jobs < 1) throw UsageError("--jobs must be at least 1");
  const experiments::PaperProfile profile = experiments::read_paper_profile(profile_file);
  const std::string runs_dir = (fs::path(args.runs_dir) / args.profile).string();
  const std::string figure_file =
      args.out.empty() ? "figures/" + args.figure + "_" + args.profile + ".png" : args.out;

  // Every config of the figure, each swept over the profile's seeds. Every sweep is checked
  // (every grid point's config loaded, as the sweep does) before the first one starts: a bad
  // config is refused at once, not after the sweeps of the configs before it.
  std::vector<SweepArguments> sweeps;
  std::vector<std::string> run_dirs;  // runs_dir/<config name>, one per config
  for (const fs::path& config_path : experiments::configs_in(figure_folder)) {
    SweepArguments sweep;
    sweep.positional = {config_path.string()};
    sweep.positional.insert(sweep.positional.end(), profile.overrides.begin(),
                            profile.overrides.end());
    sweep.positional.push_back("runs_dir=" + runs_dir);
    sweep.seeds = "0-" + std::to_string(profile.seeds - 1);
    sweep.jobs = args.jobs;
    sweep.program = args.program;
    check_sweep_arguments(sweep);
    sweeps.push_back(std::move(sweep));
    const experiments::ExperimentConfig config = experiments::load_experiment_config(
        config_path.string(), {profile.overrides.begin(), profile.overrides.end()});
    run_dirs.push_back((fs::path(runs_dir) / config.name).string());
  }
  for (const SweepArguments& sweep : sweeps) {
    out << "reproduce " << args.figure << " (" << args.profile << "): " << sweep.positional.front()
        << '\n';
    const int code = run_sweep_command(sweep, out, err);
    if (code != 0) return code;
  }

  // The figure, its tables and the wall-clock chart.
  std::error_code ignored;
  if (fs::path(figure_file).has_parent_path())
    fs::create_directories(fs::path(figure_file).parent_path(), ignored);
  PlotArguments plot;
  plot.run_dirs = run_dirs;
  plot.out = figure_file;
  return run_plot_command(plot, out, err);
}

}  // namespace nsr::cli
