// Episode videos: render every state of a policy's episodes from each camera, captioned or
// not, and encode one MP4 per camera (see episode_video.h).

#include "experiments/episode_video.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "experiments/video_cameras.h"
#include "render/camera.h"
#include "render/caption.h"
#include "render/image.h"
#include "render/scene_renderer.h"
#include "render/video_encoder.h"
#include "sim/fetch_env.h"

namespace nsr::experiments {
namespace {

// ---------------------------------------------------------------------------------------------
// Cameras
// ---------------------------------------------------------------------------------------------

// The cameras of `names`; throws std::invalid_argument when there is none, one is unknown or
// one is listed twice.
std::vector<render::Camera> cameras_of(const std::vector<std::string>& names) {
  if (names.empty()) throw std::invalid_argument("video: no camera");
  std::vector<render::Camera> cameras;
  for (auto name = names.begin(); name != names.end(); ++name) {
    if (std::find(names.begin(), name, *name) != name)
      throw std::invalid_argument("camera '" + *name + "' listed twice");
    cameras.push_back(render::Camera::named(*name));
  }
  return cameras;
}

// ---------------------------------------------------------------------------------------------
// Files that appear together
// ---------------------------------------------------------------------------------------------

// The videos of several cameras, each encoded to a temporary name beside its file
// ("<file>.tmp-<pid>", itself written through the encoder's ".partial") and renamed into place
// by commit() once every video is finished: a failure while rendering or encoding leaves none
// of them (only a failed rename, after all are complete, can leave the earlier files renamed).
// Temporary files not committed are removed.
class StagedVideoFiles {
 public:
  // The final files (one per camera).
  explicit StagedVideoFiles(std::vector<std::string> final_paths)
      : final_paths_(std::move(final_paths)) {
    for (const std::string& path : final_paths_)
      temporary_paths_.push_back(final_paths_.size() == 1
                                     ? path  // one file: the encoder's own rename is enough
                                     : path + ".tmp-" + std::to_string(::getpid()));
  }
  // Removes the temporary files that were not renamed.
  ~StagedVideoFiles() {
    if (final_paths_.size() == 1) return;
    for (std::size_t i = committed_; i < temporary_paths_.size(); ++i) {
      std::error_code ignored;
      std::filesystem::remove(temporary_paths_[i], ignored);
    }
  }
  StagedVideoFiles(const StagedVideoFiles&) = delete;
  StagedVideoFiles& operator=(const StagedVideoFiles&) = delete;

  // Where camera i's encoder writes.
  const std::string& encoder_path(std::size_t i) const { return temporary_paths_[i]; }
  // Renames every finished video into place; throws std::runtime_error naming the file.
  void commit() {
    if (final_paths_.size() == 1) return;
    for (; committed_ < final_paths_.size(); ++committed_) {
      std::error_code error;
      std::filesystem::rename(temporary_paths_[committed_], final_paths_[committed_], error);
      if (error)
        throw std::runtime_error("cannot write '" + final_paths_[committed_] +
                                 "': " + error.message());
    }
  }

 private:
  std::vector<std::string> final_paths_;      // the videos to produce, one per camera
  std::vector<std::string> temporary_paths_;  // where they are encoded until commit()
  std::size_t committed_ = 0;                 // files renamed so far
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Frames
// ---------------------------------------------------------------------------------------------

void format_video_caption(std::string_view task_id, int episode, int step, bool success,
                          std::string& caption) {
  // The numbers' digits without a temporary string (the caller's capacity is reused).
  const auto append_number = [&caption](int value) {
    char digits[16];
    const auto end = std::to_chars(digits, digits + sizeof digits, value).ptr;
    caption.append(digits, end);
  };
  caption.assign(task_id);
  caption += "  episode ";
  append_number(episode);
  caption += "  t ";
  append_number(step);
  caption += success ? "  success 1" : "  success 0";
}

double render_episode_frames(sim::FetchEnv& env, const VideoPolicy& policy, int episodes,
                             std::uint64_t seed, std::optional<double> reset_rejection,
                             const VideoSettings& settings, const VideoFrameSink& sink,
                             const std::function<void()>& on_reset) {
  const std::vector<render::Camera> cameras = cameras_of(settings.cameras);
  const render::CaptionStyle caption_style =
      render::CaptionStyle::for_image_size(settings.width, settings.height);
  render::SceneRenderer renderer;
  Eigen::VectorXd action = Eigen::VectorXd::Zero(env.spec().action_size);
  std::string caption;
  caption.reserve(96);
  VideoFrame frame;

  // Renders the env's current state from every camera into the sink.
  const auto emit_state = [&] {
    frame.success = env.result().is_success > 0.5;
    if (settings.caption)
      format_video_caption(env.spec().id, frame.episode, frame.step, frame.success, caption);
    const sim::SceneSnapshot snapshot = env.scene_snapshot();  // one snapshot for all cameras
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      render::Image image = renderer.render(snapshot, cameras[c], settings.width, settings.height);
      if (settings.caption) render::draw_caption(image, caption, caption_style);
      frame.camera_index = c;
      sink(frame, image);
    }
  };

  int successes = 0;
  for (int e = 0; e < episodes; ++e) {
    const rl::GoalObservation* observation = &env.reset(seed + std::uint64_t(e));
    if (reset_rejection)
      while ((observation->achieved_goal - observation->desired_goal).norm() <= *reset_rejection)
        observation = &env.reset();
    if (on_reset) on_reset();
    frame.episode = e;
    frame.step = 0;
    emit_state();
    for (int t = 0; t < env.spec().max_episode_steps; ++t) {
      policy(*observation, action);
      observation = &env.step(action).observation;
      frame.step = t + 1;
      emit_state();
    }
    if (frame.success) ++successes;
  }
  return episodes > 0 ? double(successes) / episodes : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Videos
// ---------------------------------------------------------------------------------------------

double record_episode_video(sim::FetchEnv& env, const VideoPolicy& policy, int episodes,
                            std::uint64_t seed, std::optional<double> reset_rejection,
                            const VideoSettings& settings, const std::string& path,
                            const std::function<void()>& on_reset) {
  cameras_of(settings.cameras);  // a bad list fails before any file is opened
  StagedVideoFiles files(camera_video_paths(path, settings.cameras));
  std::vector<std::unique_ptr<render::VideoEncoder>> encoders;
  for (std::size_t c = 0; c < settings.cameras.size(); ++c)
    encoders.push_back(std::make_unique<render::VideoEncoder>(files.encoder_path(c), settings.width,
                                                              settings.height, settings.fps));
  const double success = render_episode_frames(
      env, policy, episodes, seed, reset_rejection, settings,
      [&](const VideoFrame& frame, const render::Image& image) {
        encoders[frame.camera_index]->add_frame(image);
      },
      on_reset);
  for (const auto& encoder : encoders) encoder->finish();
  files.commit();
  return success;
}

}  // namespace nsr::experiments
