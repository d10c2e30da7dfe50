#include "experiments/training_run.h"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "experiments/episode_video.h"
#include "experiments/progress_log.h"
#include "experiments/rendering.h"
#include "experiments/tensorboard_writer.h"
#include "experiments/video_cameras.h"
#include "io/atomic_file_writer.h"
#include "rl/checkpoint.h"
#include "sim/fetch_env.h"
#include "sim/simulator_fingerprint.h"

namespace nsr::experiments {
namespace {

// Whether `name` is a temporary file's: io::AtomicFileWriter's ".<stem>.tmp-<pid>-<n><ext>",
// or one of the names that builds before it left: "<file>.tmp" (a checkpoint's, a PNG's),
// "<file>.tmp-<pid>" (an atomic write's), also with the ".partial" of a video encoder.
bool is_temporary_file_name(const std::string& name) {
  if (io::AtomicFileWriter::is_temporary_name(name)) return true;
  std::string_view legacy = name;
  constexpr std::string_view kPartial = ".partial";
  if (legacy.size() > kPartial.size() && legacy.ends_with(kPartial))
    legacy.remove_suffix(kPartial.size());
  const std::size_t at = legacy.rfind(".tmp");
  if (at == std::string_view::npos || at == 0) return false;
  const std::string_view rest = legacy.substr(at + 4);
  if (rest.empty()) return true;
  return rest.size() > 1 && rest[0] == '-' &&
         rest.find_first_not_of("0123456789", 1) == std::string_view::npos;
}

// Removes the temporary files that a killed process left in the run folder and its videos/
// (best effort). Called when a run resumes, before anything is written: no process writes
// them then (one process at a time works in a run folder; MPI ranks write after a barrier).
void remove_stale_temporary_files(const std::filesystem::path& folder) {
  for (const std::filesystem::path& place : {folder, folder / "videos"}) {
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(place, error)) {
      if (entry.is_regular_file(error) && is_temporary_file_name(entry.path().filename().string()))
        std::filesystem::remove(entry.path(), error);
    }
  }
}

}  // namespace

TrainingRun::TrainingRun(const ExperimentConfig& config, const RunFolder& folder, bool resume,
                         rl::Reducer* reducer)
    : config_(config), folder_(folder), reducer_(reducer) {
  check_config_renderable(config_);  // videos this build cannot make: refused before any write
  if (reducer_) {
    rank_ = reducer_->rank();
    processes_ = reducer_->size();
  }
  if (resume && !std::filesystem::exists(folder_.checkpoint_file(rank_)))
    throw std::runtime_error(folder_.checkpoint_file(rank_).string() +
                             ": no checkpoint to resume from");
  const std::string task = config_.task;
  trainer_ = std::make_unique<rl::Trainer>(
      to_trainer_settings(config_), [&task](int) { return sim::make_fetch_env(task); }, reducer_);
  if (resume) {
    rl::read_checkpoint(folder_.checkpoint_file(rank_).string(), *trainer_);
    resumed_ = true;
    if (rank_ == 0) remove_stale_temporary_files(folder_.path());
    // A finished run extended by more epochs is no longer finished (until it is again).
    if (rank_ == 0 && !trainer_->finished()) {
      std::error_code error;
      std::filesystem::remove(folder_.finished_marker(), error);
      if (error)
        throw std::runtime_error(folder_.finished_marker().string() +
                                 ": cannot remove the finished marker: " + error.message());
    }
  } else if (rank_ == 0) {
    folder_.create(config_, build_git_state(), read_git_state(NSR_DATA_DIR), processes_,
                   sim::default_simulator_fingerprint());
  }
  // Every rank waits until rank 0 has made the folder (a sum is a barrier).
  if (reducer_) {
    double token = 0.0;
    reducer_->sum(&token, 1);
  }
  if (rank_ == 0) {
    progress_ = std::make_unique<ProgressLog>(folder_.progress_file(), trainer_->cycles_done());
    // A resumed run's last evaluation is its kept rows' (the finished marker and the progress
    // line name it even when the run was killed after its last evaluation, or after its last
    // cycle before the marker was written).
    if (progress_->last_success_rate()) last_success_rate_ = *progress_->last_success_rate();
    tensorboard_ = std::make_unique<TensorBoardWriter>(folder_.tensorboard_folder());
    log(resume ? "resumed at cycle " + std::to_string(trainer_->cycles_done()) + ": " + banner()
               : "started: " + banner());
  }
}

TrainingRun::~TrainingRun() = default;

std::string TrainingRun::banner() const {
  std::ostringstream text;
  const long long episodes_per_epoch =
      1LL * config_.cycles_per_epoch * config_.rollouts_per_worker * config_.workers * processes_;
  text << folder_.path().string() << ": " << config_.task << ", method " << config_.method
       << ", seed " << config_.seed << ", " << processes_ << " process"
       << (processes_ > 1 ? "es" : "") << " x " << config_.workers << " worker"
       << (config_.workers > 1 ? "s" : "") << ", " << config_.epochs << " epochs of "
       << episodes_per_epoch << " episodes (" << config_.cycles_per_epoch << " cycles x "
       << config_.rollouts_per_worker << " rollouts x " << config_.workers * processes_
       << " workers), " << config_.updates_per_cycle << " updates of " << config_.batch_size
       << " per cycle";
  return text.str();
}

void TrainingRun::log(const std::string& line) {
  if (rank_ != 0) return;
  std::ofstream file(folder_.log_file(), std::ios::app);
  file << line << '\n';
  file.flush();  // a failure shows only once the buffer is written: report it here
  if (!file)
    throw std::runtime_error(folder_.log_file().string() +
                             ": cannot write: " + std::strerror(errno));
}

void TrainingRun::checkpoint() {
  rl::write_checkpoint(folder_.checkpoint_file(rank_).string(), *trainer_,
                       config_.checkpoint_buffers);
}

void TrainingRun::record_video(const rl::CycleReport& report) {
#if NSR_WITH_RENDER
  // Gymnasium's RecordVideo names: the index is the training episodes so far; the first camera's
  // video has the plain name, each other camera's "-<camera>" before ".mp4".
  const std::filesystem::path path =
      folder_.path() / "videos" / ("rl-video-episode-" + std::to_string(report.episodes) + ".mp4");
  try {
    VideoSettings settings;
    settings.cameras = parse_camera_list(config_.video_camera);
    settings.caption = config_.video_caption;
    std::filesystem::create_directories(path.parent_path());
    if (!video_env_) video_env_ = sim::make_fetch_env(config_.task);
    const double success = record_episode_video(
        *video_env_,
        [this](const rl::GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action) {
          trainer_->act(observation, action);
        },
        config_.video_episodes, rl::derived_seed(config_.seed, 0x766964656full, report.epoch),
        config_.reset_rejection, settings, path.string());
    char counts[64];
    std::snprintf(counts, sizeof counts, ": %d episodes, success %.2f", config_.video_episodes,
                  success);
    log("video " + camera_video_list(path.string(), settings.cameras) + counts);
  } catch (const std::exception& e) {
    if (config_.video_required)
      throw std::runtime_error(std::string(e.what()) +
                               " (set video_required: false to train on without videos)");
    log(std::string("warning: no video: ") + e.what());
  }
#else
  // Not reached in a build without rendering (no episode videos): the constructor refused a
  // config that asks for videos (check_config_renderable).
  throw NoRenderingError("evaluation video after epoch " + std::to_string(report.epoch));
#endif
}

bool TrainingRun::run(const std::atomic<bool>& stop,
                      const std::function<void(const RunProgress&)>& on_cycle) {
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t total = std::int64_t(config_.epochs) * config_.cycles_per_epoch;
  while (!trainer_->finished()) {
    const rl::CycleReport report = trainer_->run_cycle();
    const std::int64_t cycle = trainer_->cycles_done() - 1;
    if (report.evaluated) last_success_rate_ = report.success_rate;
    if (rank_ == 0) {
      progress_->append(report, cycle);
      const double wall = unix_time_s();
      const std::int64_t step = cycle + 1;  // cycles done, the NSR figures' x-axis
      if (report.evaluated)
        tensorboard_->add_scalar("success_rate", float(report.success_rate), step, wall);
      tensorboard_->add_scalar("actor_loss", float(report.actor_loss), step, wall);
      tensorboard_->add_scalar("critic_loss", float(report.critic_loss), step, wall);
      tensorboard_->add_scalar("rnd_loss", float(report.rnd_loss), step, wall);
      tensorboard_->add_scalar("weight_mean", float(report.weight_mean), step, wall);
      tensorboard_->add_scalar("weight_max", float(report.weight_max), step, wall);
      tensorboard_->add_scalar("env_steps", float(report.env_steps), step, wall);
      tensorboard_->flush();
      if (report.evaluated) {
        char line[256];
        std::snprintf(line, sizeof line,
                      "epoch %d cycle %d: success %.3f, env steps %lld, episodes %lld, "
                      "updates %lld, %.1f s",
                      report.epoch, report.cycle, report.success_rate,
                      static_cast<long long>(report.env_steps),
                      static_cast<long long>(report.episodes),
                      static_cast<long long>(report.updates), report.time_total_s);
        log(line);
      }
    }
    const bool epoch_done = report.end_of_epoch;
    if (epoch_done && (report.epoch + 1) % config_.checkpoint_every_epochs == 0 &&
        !trainer_->finished())
      checkpoint();
    if (epoch_done && rank_ == 0 && config_.video_every_epochs > 0 &&
        (report.epoch + 1) % config_.video_every_epochs == 0)
      record_video(report);
    if (on_cycle) {
      RunProgress progress;
      progress.report = &report;
      progress.cycles_done = trainer_->cycles_done();
      progress.cycles_total = total;
      progress.last_success_rate = last_success_rate_;
      progress.elapsed_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      on_cycle(progress);
    }
    // All ranks must agree to stop after the same cycle.
    double stop_votes = stop.load() ? 1.0 : 0.0;
    if (reducer_) reducer_->sum(&stop_votes, 1);
    if (stop_votes > 0.0 && !trainer_->finished()) {
      checkpoint();
      log("stopped at cycle " + std::to_string(trainer_->cycles_done()) +
          " after a checkpoint; continue with `nsr train --resume " + folder_.path().string() +
          "`");
      return false;
    }
  }
  checkpoint();
  if (rank_ == 0) {
    char summary[128];
    std::snprintf(summary, sizeof summary, "finished %lld cycles, last success %.3f",
                  static_cast<long long>(trainer_->cycles_done()), last_success_rate_);
    log(summary);
    folder_.mark_finished(summary);
  }
  return true;
}

}  // namespace nsr::experiments
