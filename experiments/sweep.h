#pragma once
// The grid of a sweep (`nsr sweep`, experiments/cli/sweep_command): one config file run over a
// list of seeds and the cartesian product of `--set KEY=V1,V2` options, each grid point a
// training run in its own run folder. This file plans the grid (and checks all of it before
// anything runs), tells the state of each point's folder (finished, resumable, to restart or
// new) and gives the `nsr train` command line of a point; the command runs the processes.
//
// Grid order: the settings' combinations in the order of the --set options (the last one
// varies fastest), and for each combination the seeds in the order given. With --set options
// every point's run name gets a suffix, `<name>_<key>-<value>[_<key>-<value>...]`, so that the
// points' folders <runs_dir>/<name>/seed<k>/ do not collide.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/experiment_config.h"
#include "experiments/run_folder.h"
#include "sim/printable_text.h"

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

// A sweep that cannot be planned; what() is one line naming the option (e.g. "--seeds: ...").
class SweepError : public std::runtime_error {
 public:
  // `what` with its control characters escaped (the options may hold them), so one line.
  explicit SweepError(const std::string& what) : std::runtime_error(sim::printable_text(what)) {}
};

// ---------------------------------------------------------------------------------------------
// The grid
// ---------------------------------------------------------------------------------------------

// One `--set KEY=V1,V2,...` option.
struct SweepSetting {
  std::string key;                  // a config key (not seed or name)
  std::vector<std::string> values;  // in the order given, at least one, no duplicates
};

// One run of the grid.
struct SweepPoint {
  std::size_t index = 0;               // position in the grid, from 0
  std::vector<std::string> overrides;  // applied to the config file: the common ones, then
                                       // "seed=K", the settings' "KEY=V" and "name=..."
  ExperimentConfig config;             // the config file with `overrides`
  std::filesystem::path folder;        // RunFolder::path_for(config)
};

// Parses a --seeds spec: comma-separated items, each a seed "3" or an inclusive range "1-5"
// (e.g. "1-5", "0,2,7", "3"). Throws SweepError "--seeds: ..." when it is malformed, a range is
// reversed, a seed repeats or there are more than 10000 seeds.
std::vector<std::uint64_t> parse_seed_spec(const std::string& spec);

// Parses one --set option "KEY=V1,V2,..." (key and values trimmed of blanks). Throws SweepError
// "--set TEXT: ..." when there is no '=', the key or a value is empty, a value repeats, or the
// key is `seed` (use --seeds) or `name` (the sweep names its points).
SweepSetting parse_sweep_setting(const std::string& text);

// `value` as a piece of a folder name: letters, digits and ". + -" kept, anything else '_'.
std::string folder_safe(const std::string& value);

// Plans the grid of `config_path` over `seeds` and the cartesian product of `settings`, with
// `common_overrides` ("key=value", applied first to every point). Loads the config for every
// setting value and for every point, so that every error shows before anything runs: throws
// ConfigError for a bad file or common override, SweepError naming the --set option for a bad
// setting (unknown key, bad value) and when two settings share a key, a setting and a common
// override set the same key, a common override sets `seed`, or two points would share a run
// folder. A point that asks for videos in a build without rendering is refused as its training
// would be (check_config_renderable): ConfigError for the config and common overrides,
// SweepError naming the point otherwise.
std::vector<SweepPoint> plan_sweep(const std::string& config_path,
                                   const std::vector<std::uint64_t>& seeds,
                                   const std::vector<SweepSetting>& settings,
                                   const std::vector<std::string>& common_overrides);

// ---------------------------------------------------------------------------------------------
// The state of a point
// ---------------------------------------------------------------------------------------------

// What the sweep does with a point's run folder.
enum class RunState {
  kNew,       // no run there yet: `nsr train CONFIG overrides...`
  kFinished,  // the `finished` marker is there: skipped
  kResume,    // a checkpoint is there: `nsr train --resume DIR`
  kRestart,   // config.yaml but no checkpoint (killed before its first one): the folder's files
              // are removed (clear_run_folder) and the run starts new
  kStale,     // a checkpoint made with another simulator build (metadata.yaml's fingerprint):
              // the folder is moved aside (stale_folder_path) and the run starts new
};

// The state of the run folder `folder` for a sweep whose runs use the simulator with
// fingerprint `simulator`.
RunState run_state(const RunFolder& folder, const std::string& simulator);

// Where a stale run folder is moved: <folder>.stale-<its fingerprint>, with -2, -3, ... appended
// when that exists.
std::filesystem::path stale_folder_path(const RunFolder& folder);

// Removes everything in `folder` except the entries named in `keep` (e.g. "sweep.log"); a
// missing folder is left missing. Throws std::runtime_error naming what cannot be removed.
void clear_run_folder(const RunFolder& folder, const std::vector<std::string>& keep);

// The keys whose values differ between `a` and `b` (in experiment_config_keys() order), e.g.
// to tell that a run folder's config.yaml is not the sweep's config for it.
std::vector<std::string> differing_keys(const ExperimentConfig& a, const ExperimentConfig& b);

// The arguments after the program name that run `point` in `state`: {"train", CONFIG,
// overrides...} for a new (or restarted) run, {"train", "--resume", DIR} to resume.
std::vector<std::string> train_command_line(const std::string& config_path, const SweepPoint& point,
                                            RunState state);

// ---------------------------------------------------------------------------------------------
// Sharing the grid between MPI processes
// ---------------------------------------------------------------------------------------------

// This process's place among the processes of an mpirun.
struct ProcessShare {
  int rank = 0;  // from 0
  int size = 1;  // processes (1: alone)
};

// The share of this process from the environment mpirun sets (OMPI_COMM_WORLD_SIZE and
// OMPI_COMM_WORLD_RANK of Open MPI, else PMI_SIZE and PMI_RANK), alone when the size is missing
// or 1. No MPI call is made. Throws SweepError when the variables are malformed.
ProcessShare process_share_from_environment();

// Whether the grid point `index` is `share`'s: index % size == rank.
inline bool is_in_share(std::size_t index, const ProcessShare& share) {
  return index % std::size_t(share.size) == std::size_t(share.rank);
}

}  // namespace nsr::experiments
