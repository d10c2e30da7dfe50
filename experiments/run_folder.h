#pragma once
// The folder of one training run, runs/<name>/seed<k>/, and what lives in it:
//   config.yaml        the resolved config (every key), written when the run starts
//   metadata.yaml      the git commit the program was built from and whether its tree was
//                      dirty (and the source tree's, where it differs when the run starts), the
//                      simulator's fingerprint (sim/simulator_fingerprint), host, CPU model and
//                      count, start time
//   progress.csv       one row per cycle (experiments/progress_log)
//   tensorboard/       TensorBoard event files with the same scalars
//   checkpoint.ckpt    the latest checkpoint (rank r > 0 of an MPI run: checkpoint.rank<r>.ckpt)
//   train.log          the plain progress lines
//   finished           written when the last epoch is done (sweeps skip such runs)

#include <filesystem>
#include <string>

#include "experiments/experiment_config.h"

namespace nsr::experiments {

// A git state of the project: the one a build was made from, or the source tree's now.
struct GitState {
  std::string commit = "unknown";  // `git rev-parse HEAD`, or "unknown" without git
  bool dirty = false;              // uncommitted changes to tracked files
  bool known = false;              // git answered
};

// Asks git about the repository at `repository` (the project's source folder).
GitState read_git_state(const std::filesystem::path& repository);

// The git state this program was built from (experiments/build_info.h, fixed at build time).
GitState build_git_state();

// The CPU model in the text of a /proc/cpuinfo: the value of its first "model name" line (x86),
// else of its first "Model", "Hardware" or "cpu model" line; "unknown" when there is none.
std::string cpu_model_from_cpuinfo(const std::string& cpuinfo);

// This machine's CPU model (cpu_model_from_cpuinfo of /proc/cpuinfo; "unknown" without it).
std::string read_cpu_model();

// `text` as a double-quoted YAML scalar (backslashes and quotes escaped, control characters
// dropped), e.g. for the CPU model in metadata.yaml.
std::string yaml_quoted(const std::string& text);

// One run's folder.
class RunFolder {
 public:
  // <runs_dir>/<name>/seed<seed> of a config.
  static std::filesystem::path path_for(const ExperimentConfig& config);

  // The folder at `path` (not created).
  explicit RunFolder(std::filesystem::path path) : path_(std::move(path)) {}

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path config_file() const { return path_ / "config.yaml"; }
  std::filesystem::path metadata_file() const { return path_ / "metadata.yaml"; }
  std::filesystem::path progress_file() const { return path_ / "progress.csv"; }
  std::filesystem::path tensorboard_folder() const { return path_ / "tensorboard"; }
  std::filesystem::path log_file() const { return path_ / "train.log"; }
  std::filesystem::path finished_marker() const { return path_ / "finished"; }
  // The checkpoint of MPI rank `rank` (0 when alone).
  std::filesystem::path checkpoint_file(int rank = 0) const;

  // Whether the run completed, and whether it has a checkpoint to resume from.
  bool finished() const { return std::filesystem::exists(finished_marker()); }
  bool has_checkpoint() const { return std::filesystem::exists(checkpoint_file()); }

  // Creates the folder and writes config.yaml and metadata.yaml for a new run of a program
  // built from `build`, started while the source tree was at `source_tree`, made with the
  // simulator whose fingerprint is `simulator`. metadata.yaml's git_commit and git_dirty are
  // the build's; source_commit and source_dirty are written only when the source tree is known
  // and differs from the build (a `git pull` or an edit without a rebuild). Throws
  // std::runtime_error when the folder already holds a run (naming it, and suggesting
  // `nsr train --resume`) or cannot be written.
  void create(const ExperimentConfig& config, const GitState& build, const GitState& source_tree,
              int processes, const std::string& simulator) const;
  // The simulator fingerprint metadata.yaml records ("" for a run from before fingerprints, or
  // without metadata).
  std::string recorded_simulator() const;
  // Whether the run was made with a simulator other than `simulator` (a fingerprint): its
  // recorded one is known and differs.
  bool made_with_another_simulator(const std::string& simulator) const {
    const std::string recorded = recorded_simulator();
    return !recorded.empty() && recorded != simulator;
  }
  // Reads back the run's config. Throws ConfigError.
  ExperimentConfig load_config() const;
  // Writes the `finished` marker with a one-line summary.
  void mark_finished(const std::string& summary) const;

 private:
  std::filesystem::path path_;  // runs/<name>/seed<k>
};

}  // namespace nsr::experiments
