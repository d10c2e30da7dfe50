#pragma once
// Run folders written by hand for the campaign and table tests: a config.yaml, a progress.csv
// with chosen success rates, a metadata.yaml, a train.log, and the files collect must leave
// behind (a checkpoint, TensorBoard events), without training anything.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "experiments/experiment_config.h"
#include "experiments/progress_log.h"

namespace nsr::test_support {

// What to write into a run folder.
struct WrittenRun {
  experiments::ExperimentConfig config;     // written as config.yaml (its cycles_per_epoch is used)
  std::vector<double> success;              // the evaluation after each epoch, epoch 1 first
  double seconds_per_cycle = 10.0;          // time_total_s = seconds_per_cycle x cycles done
  std::string cpu = "Test CPU 9000";        // metadata.yaml's cpu
  std::string commit = "0123456789abcdef";  // metadata.yaml's git_commit
  bool finished = true;                     // write the `finished` marker
  int log_lines = 30;                       // lines of train.log ("log line 1" ...)
};

// Writes `run` into `folder` (created): progress.csv has cycles_per_epoch rows per epoch, the
// last of each epoch evaluated with run.success[epoch - 1].
inline void write_run_folder(const std::filesystem::path& folder, const WrittenRun& run) {
  std::filesystem::create_directories(folder / "tensorboard");
  std::ofstream(folder / "config.yaml") << experiments::to_yaml(run.config);
  std::ofstream(folder / "metadata.yaml")
      << "# nsr-bullet run metadata\ngit_commit: " << run.commit
      << "\ngit_dirty: false\nhost: testhost\ncpu: \"" << run.cpu << "\"\ncpu_count: 2\n";
  std::ofstream progress(folder / "progress.csv");
  progress << experiments::ProgressLog::header() << '\n';
  const int cycles = run.config.cycles_per_epoch;
  for (std::size_t epoch = 0; epoch < run.success.size(); ++epoch) {
    for (int c = 0; c < cycles; ++c) {
      experiments::ProgressRow row;
      row.epoch = std::int64_t(epoch);
      row.cycle = std::int64_t(epoch) * cycles + c;
      row.env_steps = (row.cycle + 1) * 50;
      row.episodes = row.cycle + 1;
      row.updates = (row.cycle + 1) * 4;
      if (c == cycles - 1) row.success_rate = run.success[epoch];
      row.time_total_s = run.seconds_per_cycle * double(row.cycle + 1);
      progress << experiments::ProgressLog::format_row(row) << '\n';
    }
  }
  std::ofstream log(folder / "train.log");
  for (int i = 1; i <= run.log_lines; ++i) log << "log line " << i << '\n';
  std::ofstream(folder / "checkpoint.ckpt") << "not a real checkpoint";
  std::ofstream(folder / "tensorboard" / "events.out.tfevents.0") << "events";
  if (run.finished) std::ofstream(folder / "finished") << "finished\n";
}

}  // namespace nsr::test_support
