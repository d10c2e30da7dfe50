#pragma once
// One training run from its config to its run folder: builds the trainer on the config's task
// (sim/), starts the folder or resumes it from its checkpoint, runs the cycles, and after each
// one appends progress.csv, TensorBoard scalars and the log, and writes checkpoints on the
// config's schedule, at the end and when asked to stop. The command line (cli/train_command)
// adds the terminal display and Ctrl-C; sweeps run it in child processes.

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "experiments/experiment_config.h"
#include "experiments/run_folder.h"
#include "rl/reducer.h"
#include "rl/trainer.h"

namespace nsr::sim {
class FetchEnv;
}  // namespace nsr::sim

namespace nsr::experiments {

class ProgressLog;
class TensorBoardWriter;

// What a run reports after every cycle.
struct RunProgress {
  const rl::CycleReport* report = nullptr;  // the cycle
  std::int64_t cycles_done = 0;             // of the run
  std::int64_t cycles_total = 0;            // epochs x cycles per epoch
  double last_success_rate = -1.0;          // the last evaluation (-1: none yet)
  double elapsed_s = 0.0;                   // wall time of this process's session
};

// A run of one config in its folder.
class TrainingRun {
 public:
  // Builds the trainer for `config`; with `resume` the folder must hold a checkpoint (which is
  // read) and progress.csv is cut back to it; otherwise the folder is created (and must not hold
  // a run). `reducer` joins MPI processes (null: alone); only rank 0 writes the logs. Throws
  // ConfigError before anything is written when the config asks for videos and this build has
  // no rendering (check_config_renderable, experiments/rendering.h).
  TrainingRun(const ExperimentConfig& config, const RunFolder& folder, bool resume,
              rl::Reducer* reducer = nullptr);
  ~TrainingRun();

  // Runs until the last epoch or until `stop` becomes true (checked after every cycle); calls
  // `on_cycle` after each cycle. Writes a checkpoint at the end either way. Returns true when
  // the run finished (the `finished` marker is then written).
  bool run(const std::atomic<bool>& stop, const std::function<void(const RunProgress&)>& on_cycle);

  // The one-line description of the run printed when it starts.
  std::string banner() const;
  const RunFolder& folder() const { return folder_; }
  rl::Trainer& trainer() { return *trainer_; }

 private:
  // Appends one line to train.log (rank 0).
  void log(const std::string& line);
  // Writes this rank's checkpoint.
  void checkpoint();
  // Records the evaluation video after the epoch of `report` (rank 0).
  void record_video(const rl::CycleReport& report);

  ExperimentConfig config_;
  RunFolder folder_;
  rl::Reducer* reducer_;  // may be null
  int rank_ = 0;
  int processes_ = 1;
  std::unique_ptr<rl::Trainer> trainer_;
  std::unique_ptr<ProgressLog> progress_;           // rank 0 only
  std::unique_ptr<TensorBoardWriter> tensorboard_;  // rank 0 only
  std::unique_ptr<sim::FetchEnv> video_env_;        // the videos' own env (rank 0)
  bool resumed_ = false;
  double last_success_rate_ = -1.0;
};

}  // namespace nsr::experiments
