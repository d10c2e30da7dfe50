// The nsr command line (see app.h).

#include "experiments/cli/app.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "experiments/build_info.h"
#include "experiments/cli/arguments.h"
#include "experiments/cli/campaign_command.h"
#include "experiments/cli/demo_command.h"
#include "experiments/cli/eval_command.h"
#include "experiments/cli/fk_command.h"
#include "experiments/cli/no_rendering_command.h"
#include "experiments/cli/plot_command.h"
#include "experiments/cli/render_command.h"
#include "experiments/cli/reproduce_command.h"
#include "experiments/cli/rollout_command.h"
#include "experiments/cli/snapshot_command.h"
#include "experiments/cli/sweep_command.h"
#include "experiments/cli/train_command.h"
#include "experiments/experiment_config.h"
#include "experiments/rendering.h"

namespace nsr::cli {
namespace {

// ---------------------------------------------------------------------------------------------
// Error lines
// ---------------------------------------------------------------------------------------------

// `message` on one line: line breaks become blanks, surrounding blanks are dropped.
std::string one_line(std::string_view message) {
  std::string line;
  line.reserve(message.size());
  for (const char c : message) {
    const bool blank = c == '\n' || c == '\r' || c == '\t' || c == ' ';
    if (blank && (line.empty() || line.back() == ' ')) continue;
    line.push_back(blank ? ' ' : c);
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

// Writes "<prefix>: error: <message>" as one line and returns `exit_code`.
int report(std::ostream& err, const std::string& prefix, std::string_view message, int exit_code) {
  err << prefix << ": error: " << one_line(message) << '\n' << std::flush;
  return exit_code;
}

// The first argument that is not an option: the command name (nsr has no top-level options
// that take a value), or empty.
std::string_view first_positional(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (!arg.empty() && arg.front() != '-') return arg;
  }
  return {};
}

// The message of a parse error: arguments nobody takes are named as unknown options or
// unexpected arguments (CLI11 would say "A subcommand is required" for `nsr --bogus`), other
// errors keep CLI11's text.
std::string parse_error_message(const CLI::ParseError& error, const CLI::App& app) {
  const std::vector<std::string> extras = app.remaining(true);
  if (extras.empty()) return error.what();
  const std::string& first = extras.front();
  const bool is_option = first.size() > 1 && first.front() == '-';
  return std::string(is_option ? "unknown option '" : "unexpected argument '") + first + "'";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Entry point
// ---------------------------------------------------------------------------------------------

namespace {

// run_nsr without its last-resort handler.
int run_nsr_unguarded(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "nsr-bullet: the Fetch manipulation benchmark (Reach, Push, PickAndPlace, Slide) in "
      "Bullet",
      "nsr"};
  app.require_subcommand(1);

  FkArguments fk_args;
  CLI::App* const fk = add_fk_command(app, fk_args);
  DemoArguments demo_args;
  CLI::App* const demo = add_demo_command(app, demo_args);
  RolloutArguments rollout_args;
  CLI::App* const rollout = add_rollout_command(app, rollout_args);
  TrainArguments train_args;
  CLI::App* const train = add_train_command(app, train_args);
  train_args.interactive = &out == &std::cout && isatty(STDOUT_FILENO);
  SweepArguments sweep_args;
  CLI::App* const sweep = add_sweep_command(app, sweep_args);
  // The commands that need rendering: in a build without it (NSR_WITH_RENDER=OFF) listed all
  // the same, each refusing in one line (cli/no_rendering_command.h).
#if NSR_WITH_RENDER
  SnapshotArguments snapshot_args;
  CLI::App* const snapshot = add_snapshot_command(app, snapshot_args);
  RenderArguments render_args;
  CLI::App* const render = add_render_command(app, render_args);
#else
  CLI::App* const snapshot = add_no_rendering_command(app, "snapshot", kSnapshotSummary);
  CLI::App* const render = add_no_rendering_command(app, "render", kRenderSummary);
#endif
  ReproduceArguments reproduce_args;
  CLI::App* const reproduce = add_reproduce_command(app, reproduce_args);
  EvalArguments eval_args;
  CLI::App* const eval = add_eval_command(app, eval_args);
  PlotArguments plot_args;
  CLI::App* const plot = add_plot_command(app, plot_args);
  CampaignArguments campaign_args;
  CLI::App* const campaign = add_campaign_command(app, campaign_args);

  app.add_flag("--version")
      ->description(
          "print the version, the commit it was built from, the build type, the instruction "
          "set and whether it has rendering");
  if (argc == 2 && std::string_view(argv[1]) == "--version") {
    out << experiments::build_description() << '\n';
    return 0;
  }

  // No command at all: the help, as a usage error.
  if (argc <= 1) {
    err << app.help();
    return kUsageExitCode;
  }

  // An unknown command gets its own message instead of CLI11's "A subcommand is required".
  const std::string_view command = first_positional(argc, argv);
  CLI::App* selected = nullptr;
  if (!command.empty()) {
    try {
      selected = app.get_subcommand(std::string(command));
    } catch (const CLI::OptionNotFound&) {
      return report(err, "nsr", "unknown command '" + std::string(command) + "' (see nsr --help)",
                    kUsageExitCode);
    }
  }
  const std::string prefix = selected ? "nsr " + selected->get_name() : std::string("nsr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    const std::string hint = selected ? " (see " + prefix + " --help)" : " (see nsr --help)";
    return report(err, prefix, parse_error_message(e, app) + hint, kUsageExitCode);
  }

  try {
    if (fk->parsed()) return run_fk_command(fk_args, out);
    if (demo->parsed()) return run_demo_command(demo_args, out);
    if (rollout->parsed()) return run_rollout_command(rollout_args, out, err);
    if (train->parsed()) return run_train_command(train_args, out, err);
    if (sweep->parsed()) return run_sweep_command(sweep_args, out, err);
    if (reproduce->parsed()) return run_reproduce_command(reproduce_args, out, err);
#if NSR_WITH_RENDER
    if (snapshot->parsed()) return run_snapshot_command(snapshot_args, out);
    if (render->parsed()) return run_render_command(render_args, out);
#else
    if (snapshot->parsed() || render->parsed()) run_no_rendering_command();
#endif
    if (eval->parsed()) return run_eval_command(eval_args, out);
    if (plot->parsed()) return run_plot_command(plot_args, out, err);
    if (campaign->parsed()) return run_campaign_command(campaign_args, out, err);
    return report(err, prefix, "no command ran (see nsr --help)", kUsageExitCode);
  } catch (const UsageError& e) {
    return report(err, prefix, e.what(), kUsageExitCode);
  } catch (const experiments::ConfigError& e) {
    return report(err, prefix, e.what(), kUsageExitCode);
  } catch (const std::exception& e) {
    return report(err, prefix, e.what(), kFailureExitCode);
  }
}

}  // namespace

int run_nsr(int argc, char** argv, std::ostream& out, std::ostream& err) {
  try {
    return run_nsr_unguarded(argc, argv, out, err);
  } catch (const std::exception& e) {  // e.g. building the CLI11 app itself failed
    return report(err, "nsr", e.what(), kFailureExitCode);
  }
}

}  // namespace nsr::cli
