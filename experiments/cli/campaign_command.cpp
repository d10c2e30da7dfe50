// `nsr campaign run|status|collect` (see campaign_command.h).

#include "experiments/cli/campaign_command.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <ostream>
#include <set>
#include <system_error>
#include <vector>

#include "experiments/campaign.h"
#include "experiments/campaign_collect.h"
#include "experiments/campaign_lock.h"
#include "experiments/cli/arguments.h"
#include "experiments/cli/plot_command.h"
#include "experiments/cli/sweep_command.h"
#include "experiments/cli/train_command.h"
#include "experiments/comparison_table.h"
#include "experiments/run_folder.h"
#include "experiments/run_results.h"
#include "sim/data_directory.h"
#include "sim/simulator_fingerprint.h"

namespace nsr::cli {

namespace {

namespace fs = std::filesystem;
using experiments::CampaignRunState;
using experiments::PlannedJob;

// ---------------------------------------------------------------------------------------------
// Where things are
// ---------------------------------------------------------------------------------------------

// The job list file: CAMPAIGN, or the project's results/campaign.yaml.
fs::path campaign_file(const CampaignArguments& args) {
  if (!args.file.empty()) return args.file;
  return sim::data_directory() / "results" / "campaign.yaml";
}

// The runs folder (absolute): --runs-dir, else $NSR_CAMPAIGN_DIR, else ~/nsr-campaign.
fs::path runs_folder(const CampaignArguments& args) {
  fs::path folder;
  if (!args.runs_dir.empty()) {
    folder = args.runs_dir;
  } else if (const char* variable = std::getenv("NSR_CAMPAIGN_DIR"); variable && *variable) {
    folder = variable;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    folder = fs::path(home) / "nsr-campaign";
  } else {
    throw UsageError("--runs-dir is needed (neither NSR_CAMPAIGN_DIR nor HOME is set)");
  }
  return fs::absolute(folder).lexically_normal();
}

// The results folder: --results-dir, else the folder of the job list.
fs::path results_folder(const CampaignArguments& args) {
  if (!args.results_dir.empty()) return args.results_dir;
  const fs::path parent = campaign_file(args).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// "1 run" or "3 runs".
std::string runs_text(std::size_t count) {
  return std::to_string(count) + (count == 1 ? " run" : " runs");
}

// The distinct runs of the plan (a run listed by two jobs counts once).
std::vector<const experiments::SweepPoint*> distinct_runs(const std::vector<PlannedJob>& planned) {
  std::vector<const experiments::SweepPoint*> runs;
  std::set<fs::path> seen;
  for (const PlannedJob& plan : planned)
    for (const experiments::CampaignSweep& sweep : plan.sweeps)
      for (const experiments::SweepPoint& point : sweep.points)
        if (seen.insert(point.folder).second) runs.push_back(&point);
  return runs;
}

// Whether the run of `point` (of a job of `figure`) need not run here: it is not finished in the
// runs folder, but results/ holds it whole, made with this build's simulator (an earlier
// machine ran it).
bool in_results_only(const fs::path& results, const std::string& figure,
                     const experiments::SweepPoint& point) {
  return !experiments::RunFolder(point.folder).finished() &&
         experiments::collected_with_simulator(results, figure, point,
                                               sim::default_simulator_fingerprint());
}

// "job 2/5: fig3 (profile paper, seeds 0-2)".
std::string job_title(const PlannedJob& plan, std::size_t index, std::size_t count) {
  return "job " + std::to_string(index + 1) + "/" + std::to_string(count) + ": " + plan.job.figure +
         " (profile " + plan.job.profile + ", seeds " + plan.job.seeds + ")";
}

// ---------------------------------------------------------------------------------------------
// run
// ---------------------------------------------------------------------------------------------

// `nsr campaign run`.
int run_jobs(const CampaignArguments& args, const experiments::Campaign& campaign,
             const std::vector<PlannedJob>& planned, const fs::path& runs, const fs::path& results,
             std::ostream& out, std::ostream& err) {
  if (args.jobs < 1)
    throw UsageError("--jobs: expected at least 1, got " + std::to_string(args.jobs));
  const experiments::CampaignLock lock(runs);
  const auto say = [&](const std::string& line) { out << line << '\n' << std::flush; };

  const std::vector<const experiments::SweepPoint*> all = distinct_runs(planned);
  std::size_t finished = 0;
  for (const experiments::SweepPoint* point : all)
    finished += experiments::campaign_run_status(*point).state == CampaignRunState::kFinished;
  say("nsr campaign: " + campaign.file.string() + ": " + std::to_string(planned.size()) +
      " jobs, " + runs_text(all.size()) + " (" + std::to_string(finished) + " finished) in " +
      runs.string() + ", " + std::to_string(args.jobs) + " at a time (pid " +
      std::to_string(::getpid()) + ")");

  std::vector<std::string> failed_jobs;
  for (std::size_t j = 0; j < planned.size(); ++j) {
    const PlannedJob& plan = planned[j];
    say("nsr campaign: " + job_title(plan, j, planned.size()) + ": " +
        std::to_string(plan.sweeps.size()) + " config" + (plan.sweeps.size() == 1 ? "" : "s"));
    bool failed = false;
    for (const experiments::CampaignSweep& campaign_sweep : plan.sweeps) {
      // The seeds to run: all but those results/ holds whole from this simulator.
      std::string seeds;
      for (const experiments::SweepPoint& point : campaign_sweep.points) {
        if (in_results_only(results, plan.job.figure, point)) {
          say("nsr campaign: " + point.folder.lexically_relative(runs).string() +
              ": in results/ from this simulator (" + sim::default_simulator_fingerprint() +
              "), not run again");
          continue;
        }
        if (!seeds.empty()) seeds += ',';
        seeds += std::to_string(point.config.seed);
      }
      if (seeds.empty()) continue;
      SweepArguments sweep;
      sweep.positional = {campaign_sweep.config.string()};
      sweep.positional.insert(sweep.positional.end(), campaign_sweep.overrides.begin(),
                              campaign_sweep.overrides.end());
      sweep.seeds = seeds;
      sweep.jobs = args.jobs;
      sweep.program = args.program;
      const int code = run_sweep_command(sweep, out, err);
      if (code == kInterruptedExitCode) {
        say("nsr campaign: stopped in " + job_title(plan, j, planned.size()) +
            "; start it again to continue");
        return kInterruptedExitCode;
      }
      failed = failed || code != 0;
    }
    if (failed) failed_jobs.push_back(std::to_string(j + 1));
  }

  std::size_t done = 0;
  for (const experiments::SweepPoint* point : all)
    done += experiments::campaign_run_status(*point).state == CampaignRunState::kFinished;
  say("nsr campaign: done: " + std::to_string(done) + " of " + runs_text(all.size()) + " finished");
  if (failed_jobs.empty()) return 0;
  std::string jobs;
  for (const std::string& job : failed_jobs) jobs += (jobs.empty() ? "" : ", ") + job;
  err << "nsr campaign: error: runs failed in job" << (failed_jobs.size() == 1 ? " " : "s ") << jobs
      << " (see the sweep lines above and sweep.log in the runs' folders)\n"
      << std::flush;
  return kFailureExitCode;
}

// ---------------------------------------------------------------------------------------------
// status
// ---------------------------------------------------------------------------------------------

// `nsr campaign status`.
int print_status(const experiments::Campaign& campaign, const std::vector<PlannedJob>& planned,
                 const fs::path& runs, const fs::path& results, std::ostream& out) {
  const std::optional<std::string> holder = experiments::campaign_lock_holder(runs);
  out << "nsr campaign: " << campaign.file.string() << ", runs in " << runs.string() << ": "
      << (holder ? "running (pid " + *holder + ")" : std::string("not running")) << '\n';
  std::map<fs::path, CampaignRunState> states;  // every distinct run
  for (std::size_t j = 0; j < planned.size(); ++j) {
    const PlannedJob& plan = planned[j];
    std::vector<std::string> lines;
    int counts[4] = {0, 0, 0, 0};  // finished, in progress, not started, in results
    for (const experiments::CampaignSweep& sweep : plan.sweeps) {
      for (const experiments::SweepPoint& point : sweep.points) {
        experiments::CampaignRunStatus status = experiments::campaign_run_status(point);
        if (status.state != CampaignRunState::kFinished &&
            in_results_only(results, plan.job.figure, point))
          status.state = CampaignRunState::kInResults;
        states[point.folder] = status.state;
        ++counts[int(status.state)];
        std::string line = "  ";
        const std::string epochs =
            std::to_string(status.epochs_done) + " of " + std::to_string(status.epochs) + " epochs";
        const std::string time =
            status.time_total_s ? ", " + experiments::duration_text(*status.time_total_s) : "";
        switch (status.state) {
          case CampaignRunState::kFinished:
            line += "finished     ";
            break;
          case CampaignRunState::kInProgress:
            line += "in progress  ";
            break;
          case CampaignRunState::kNotStarted:
            line += "not started  ";
            break;
          case CampaignRunState::kInResults:
            line += "in results   ";
            break;
        }
        line += point.folder.lexically_relative(runs).string();
        if (status.state == CampaignRunState::kInResults)
          line += "  (results/, this simulator)";
        else if (status.state != CampaignRunState::kNotStarted)
          line += "  " + epochs + time;
        lines.push_back(line);
      }
    }
    out << job_title(plan, j, planned.size()) << ": " << counts[0] << " finished, " << counts[1]
        << " in progress, " << counts[2] << " not started"
        << (counts[3] ? ", " + std::to_string(counts[3]) + " in results" : std::string()) << '\n';
    for (const std::string& line : lines) out << line << '\n';
  }
  int totals[4] = {0, 0, 0, 0};
  for (const auto& [folder, state] : states) ++totals[int(state)];
  out << "total: " << runs_text(states.size()) << ": " << totals[0] << " finished, " << totals[1]
      << " in progress, " << totals[2] << " not started"
      << (totals[3] ? ", " + std::to_string(totals[3]) + " in results" : std::string()) << '\n';
  return 0;
}

// ---------------------------------------------------------------------------------------------
// collect
// ---------------------------------------------------------------------------------------------

// `nsr campaign collect`.
int collect(const experiments::Campaign& campaign, const std::vector<PlannedJob>& planned,
            const fs::path& results, std::ostream& out, std::ostream& err) {
  std::error_code error;
  fs::create_directories(results, error);
  if (error) throw std::runtime_error(results.string() + ": cannot create: " + error.message());

  // The finished runs into results/.
  const std::vector<experiments::CollectedRun> collected =
      experiments::collect_finished_runs(planned, results);
  int changed = 0;
  for (const experiments::CollectedRun& run : collected) {
    out << "collected " << run.from.string() << " -> " << run.to.string()
        << (run.changed ? "" : " (unchanged)") << '\n';
    changed += run.changed;
  }
  out << "nsr campaign: " << collected.size() << " finished runs, " << changed
      << " new or changed\n"
      << std::flush;

  // The tables, recomputed from what results/ holds.
  const std::vector<experiments::CampaignFigure> figures = experiments::campaign_figures(campaign);
  std::vector<experiments::FigureComparison> comparisons;
  std::vector<std::vector<fs::path>> figure_runs;
  experiments::BootstrapSettings bootstrap;
  bootstrap.resamples = kDefaultBootstrapResamples;
  for (const experiments::CampaignFigure& figure : figures) {
    const fs::path folder = results / figure.name;
    std::vector<fs::path> runs;
    if (fs::is_directory(folder, error)) runs = experiments::find_run_folders(folder);
    comparisons.push_back(runs.empty()
                              ? experiments::FigureComparison{}
                              : experiments::compare_figure(runs, figure.reference, bootstrap));
    figure_runs.push_back(runs);
  }
  std::map<std::string, std::size_t> listed;  // figure -> runs of the job list
  for (const PlannedJob& plan : planned)
    for (const experiments::CampaignSweep& sweep : plan.sweeps)
      listed[plan.job.figure] += sweep.points.size();

  std::string section =
      "## Results and the published curves\n\n"
      "Generated by `nsr campaign collect` from the job list `" +
      campaign.file.filename().string() +
      "` and the runs copied under `<figure>/<run name>/seed<k>/`: the IQM over seeds of the "
      "success rate after each epoch, with its 95 % stratified-bootstrap interval (2000 "
      "resamples), recomputed from the copied progress.csv files on every collect. Epoch E is "
      "the evaluation after E epochs.\n\n";
  const std::string headline = experiments::push_headline_markdown(figures, comparisons);
  if (!headline.empty()) section += headline + "\n";
  for (std::size_t f = 0; f < figures.size(); ++f) {
    // What is there of what the job list asks for.
    const std::string note = "Collected: " + runs_text(figure_runs[f].size()) +
                             " (the job list has " + runs_text(listed[figures[f].name]) + ").";
    section +=
        experiments::figure_markdown(figures[f], comparisons[f],
                                     figures[f].name + "/" + figures[f].name + ".png", note) +
        "\n";
  }
  const fs::path readme = results / "README.md";
  experiments::write_generated_section(readme, section);
  out << "wrote " << readme.string() << '\n';

  // The plots.
  for (std::size_t f = 0; f < figures.size(); ++f) {
    if (figure_runs[f].empty()) continue;
    for (const std::string extension : {".png", ".svg"}) {
      PlotArguments plot;
      plot.run_dirs = {(results / figures[f].name).string()};
      plot.out = (results / figures[f].name / (figures[f].name + extension)).string();
      plot.x = "epochs";
      plot.stat = "iqm";
      run_plot_command(plot, out, err);
    }
  }
  return 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

CLI::App* add_campaign_command(CLI::App& app, CampaignArguments& args) {
  CLI::App* campaign = app.add_subcommand(
      "campaign",
      "A results campaign that outlasts sessions: run the job list (results/campaign.yaml) in "
      "the background, see where it stands, collect the finished runs into results/");
  campaign->require_subcommand(1);
  struct Action {
    const char* name;
    const char* help;
  };
  for (const Action action :
       {Action{"run", "Run the jobs in order (finished runs skipped, stopped ones resumed)"},
        Action{"status", "Each job's runs: finished, in progress (epochs done) or not started"},
        Action{
            "collect",
            "Copy the finished runs into results/, redraw the figures and rewrite the tables"}}) {
    CLI::App* sub = campaign->add_subcommand(action.name, action.help);
    sub->add_option("campaign", args.file, "the job list (default results/campaign.yaml)");
    sub->add_option("--runs-dir", args.runs_dir,
                    "the runs folder (default $NSR_CAMPAIGN_DIR, else ~/nsr-campaign)");
    const std::string name = action.name;
    if (name == "run") {
      sub->add_option("--jobs,-j", args.jobs, "runs at a time (default 1)");
      sub->add_option("--program", args.program)->group("");  // hidden: for the tests
    }
    sub->add_option("--results-dir", args.results_dir,
                    name == "collect"
                        ? "where the runs are copied to (default the job list's folder)"
                        : "the collected results; runs there whole from this simulator are not "
                          "run again (default the job list's folder)");
    sub->parse_complete_callback([&args, name] { args.action = name; });
  }
  return campaign;
}

int run_campaign_command(const CampaignArguments& args, std::ostream& out, std::ostream& err) {
  const fs::path file = campaign_file(args);
  const fs::path runs = runs_folder(args);
  const experiments::Campaign campaign = experiments::load_campaign(file, sim::data_directory());
  const std::vector<PlannedJob> planned = experiments::plan_campaign(campaign, runs);
  if (args.action == "run")
    return run_jobs(args, campaign, planned, runs, results_folder(args), out, err);
  if (args.action == "status")
    return print_status(campaign, planned, runs, results_folder(args), out);
  if (args.action == "collect") return collect(campaign, planned, results_folder(args), out, err);
  throw UsageError("expected run, status or collect (see nsr campaign --help)");
}

}  // namespace nsr::cli
