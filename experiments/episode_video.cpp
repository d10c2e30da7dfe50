// Episode videos: render every state of a policy's episodes from each camera, captioned or
// not, and encode one MP4 per camera (see episode_video.h).

#include "experiments/episode_video.h"

#include <charconv>
#include <memory>

#include "experiments/video_cameras.h"
#include "io/atomic_file_writer.h"
#include "render/camera.h"
#include "render/caption.h"
#include "render/image.h"
#include "render/scene_renderer.h"
#include "render/video_encoder.h"
#include "rl/reset_with_rejection.h"
#include "sim/fetch_env.h"

namespace nsr::experiments {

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
  const std::vector<render::Camera> cameras = cameras_named(settings.cameras);
  const render::CaptionStyle caption_style =
      render::CaptionStyle::for_image_size(settings.width, settings.height);
  render::SceneRenderer renderer;
  Eigen::VectorXd action = Eigen::VectorXd::Zero(env.spec().action_size);
  std::string caption;
  caption.reserve(96);
  VideoFrame frame;
  render::Image image;  // every frame is drawn into the same image

  // Renders the env's current state from every camera into the sink.
  const auto emit_state = [&] {
    frame.success = env.result().is_success > 0.5;
    if (settings.caption)
      format_video_caption(env.spec().id, frame.episode, frame.step, frame.success, caption);
    const sim::SceneSnapshot snapshot = env.scene_snapshot();  // one snapshot for all cameras
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      renderer.render(snapshot, cameras[c], settings.width, settings.height, image);
      if (settings.caption) render::draw_caption(image, caption, caption_style);
      frame.camera_index = c;
      sink(frame, image);
    }
  };

  int successes = 0;
  for (int e = 0; e < episodes; ++e) {
    const rl::GoalObservation* observation =
        &rl::reset_with_rejection(env, seed + std::uint64_t(e), reset_rejection);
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
  cameras_named(settings.cameras);  // a bad list fails before any file is opened
  // Every video is finished under its temporary name (io/atomic_file_writer.h) before the first
  // is renamed into place, so a failure while rendering or encoding leaves none (only a failed
  // commit, once all are complete, can leave the earlier ones in place). On a failure the
  // encoders (destroyed first) close their files, then the writers remove them. The encoders
  // name the videos, not the temporary files, in their errors.
  std::vector<std::unique_ptr<io::AtomicFileWriter>> files;
  std::vector<std::unique_ptr<render::VideoEncoder>> encoders;
  for (const std::string& file : camera_video_paths(path, settings.cameras)) {
    files.push_back(std::make_unique<io::AtomicFileWriter>(file));
    encoders.push_back(std::make_unique<render::VideoEncoder>(*files.back(), settings.width,
                                                              settings.height, settings.fps));
  }
  const double success = render_episode_frames(
      env, policy, episodes, seed, reset_rejection, settings,
      [&](const VideoFrame& frame, const render::Image& image) {
        encoders[frame.camera_index]->add_frame(image);
      },
      on_reset);
  for (const auto& encoder : encoders) encoder->finish();
  for (const auto& file : files) file->commit();
  return success;
}

}  // namespace nsr::experiments
