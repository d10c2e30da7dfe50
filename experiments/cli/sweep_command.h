#pragma once
// `nsr sweep`: runs one config over seeds and settings, each run an `nsr train` child process.
//
//   nsr sweep CONFIG --seeds SPEC [--set KEY=V1,V2,...]... [--jobs J] [key=value ...]
//
//   --seeds SPEC     the seeds: a range "1-5", a list "0,2,7" or one seed "3" (required)
//   --set KEY=V,...  one more grid axis (repeatable; the grid is the cartesian product of all
//                    --set options times the seeds); each point's run is named
//                    <name>_<key>-<value>[_<key>-<value>...] so that the folders differ,
//                    and labelled "<label or method> key=value..." so that plots show one
//                    curve per point (a config without a label swept over methods alone keeps
//                    the method names)
//   --jobs J         runs at a time (default 1)
//   key=value        overrides for every run (e.g. a profile's settings: epochs=2 workers=1)
//
// Examples:
//   nsr sweep experiments/paper/fig3/push_nsr.yaml --seeds 1-5 --jobs 2
//   nsr sweep experiments/quickstart.yaml --seeds 0-2 --set method=none,nsr epochs=4
//   mpirun -np 4 nsr sweep experiments/paper/fig3/push_nsr.yaml --seeds 1-8
//
// Every grid point is checked (its config loaded) before anything runs. Each run goes to its
// folder runs/<name>/seed<k>/ (experiments/run_folder.h), and its output to sweep.log there
// (appended). A finished run (its `finished` marker) is skipped, one with a checkpoint is
// resumed (`nsr train --resume DIR`), one with a config.yaml but no checkpoint (killed before
// its first one) has its files removed (sweep.log kept) and starts again, any other starts new.
// So a sweep that was stopped or killed is continued by running the same command again.
// One line is printed per run started, skipped, finished, failed or stopped, then a summary.
// Under mpirun (OMPI_COMM_WORLD_SIZE > 1) rank r runs the grid points i with i % size == r,
// each rank J at a time; the children are started as plain processes (the MPI variables are
// removed from their environment). Ctrl-C (SIGINT or SIGTERM) is passed on to the runs as
// SIGINT: each checkpoints and stops, and the sweep exits with 130 once they all have. A sweep
// that dies otherwise (SIGKILL included) leaves no run behind: each gets SIGINT from the kernel
// (PR_SET_PDEATHSIG) and checkpoints and stops, so the same command continues them.
// Exit code: 0 when every run finished (or was skipped), 1 when any run failed, 2 for a bad
// command line or config, 130 when stopped.

#include <iosfwd>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// The arguments of `nsr sweep` as typed.
struct SweepArguments {
  std::vector<std::string> positional;  // CONFIG then key=value overrides for every run
  std::string seeds;                    // --seeds SPEC
  std::vector<std::string> settings;    // --set KEY=V1,V2 (each option once)
  int jobs = 1;                         // --jobs J: runs at a time
  std::string program;  // --program PATH (hidden): the nsr executable the runs use; empty: this
                        // process's own (/proc/self/exe); the tests name the built nsr
};

// Adds the `sweep` subcommand to `app`, binding its options to `args`.
CLI::App* add_sweep_command(CLI::App& app, SweepArguments& args);

// Runs `nsr sweep`, printing its lines to `out` (and a failure line to `err`). Throws
// UsageError on a bad command line, ConfigError on a bad config (before any run starts) and
// std::runtime_error when a run folder cannot be prepared. Returns 0 when every run of this
// process's share finished or was skipped, 1 when any failed, kInterruptedExitCode (130) when
// SIGINT or SIGTERM stopped the sweep.
int run_sweep_command(const SweepArguments& args, std::ostream& out, std::ostream& err);

// The checks run_sweep_command makes before any run starts (the command line, and every grid
// point's config loaded and checked), without running anything: throws as it does.
void check_sweep_arguments(const SweepArguments& args);

}  // namespace nsr::cli
