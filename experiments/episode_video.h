#pragma once
// Evaluation videos: episodes of a policy on a Fetch task, every state rendered off-screen
// (render/) and encoded into MP4s (H.264, yuv420p, 25 fps): 51 frames per 50-step episode,
// the state after reset first. Each state is simulated once and rendered from every camera of
// the settings, one video per camera, optionally with a caption of task, episode, step and
// success. Used by `nsr render` and by training's video schedule.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rl/goal_env.h"

namespace nsr::render {
struct Image;
}  // namespace nsr::render

namespace nsr::sim {
class FetchEnv;
}  // namespace nsr::sim

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------------

// The action of a policy for an observation.
using VideoPolicy =
    std::function<void(const rl::GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action)>;

// How the videos look.
struct VideoSettings {
  // render::Camera::named names, one video each (see camera_video_paths), none twice.
  std::vector<std::string> cameras = {"default"};
  int width = 640;       // pixels (even)
  int height = 480;      // pixels (even)
  int fps = 25;          // one frame per env step
  bool caption = false;  // format_video_caption() drawn on every frame (render/caption.h)
};

// ---------------------------------------------------------------------------------------------
// Frames
// ---------------------------------------------------------------------------------------------

// Which frame of a recording an image is.
struct VideoFrame {
  std::size_t camera_index = 0;  // into VideoSettings::cameras
  int episode = 0;               // 0-based episode of the recording
  int step = 0;                  // 0: the state after reset, then 1 .. max_episode_steps
  bool success = false;          // is_success of this state
};

// Receives each rendered frame (caption drawn, if any): for every state, camera by camera.
// The image is valid during the call only.
using VideoFrameSink = std::function<void(const VideoFrame& frame, const render::Image& image)>;

// Writes the caption of a frame into `caption` (its old text replaced, its capacity reused):
// "<task>  episode <e>  t <step>  success <0|1>", e.g. "FetchPush  episode 3  t 17  success 0".
void format_video_caption(std::string_view task_id, int episode, int step, bool success,
                          std::string& caption);

// Runs `episodes` episodes of `policy` on `env` (episode e reset with seed + e, again while
// ||ag - g|| <= reset_rejection) and renders every state from each of settings.cameras,
// captioned when settings.caption, into `sink`. Returns the fraction of episodes that succeeded
// at their last step. `on_reset` (if any) is called after each episode's reset (a scripted
// policy restarts there). Throws std::invalid_argument on a bad camera list (see
// cameras_named) and std::runtime_error when rendering (OSMesa) fails.
double render_episode_frames(sim::FetchEnv& env, const VideoPolicy& policy, int episodes,
                             std::uint64_t seed, std::optional<double> reset_rejection,
                             const VideoSettings& settings, const VideoFrameSink& sink,
                             const std::function<void()>& on_reset = {});

// ---------------------------------------------------------------------------------------------
// Videos
// ---------------------------------------------------------------------------------------------

// Records the episodes of render_episode_frames into one MP4 per camera, at
// camera_video_paths(path, settings.cameras): `path` for the first camera, `<stem>-<camera>.mp4`
// beside it for each other. Every file is written in full or not at all: the videos are
// finished under temporary names (io/atomic_file_writer.h) and renamed into place only once all
// of them are complete. Returns the success fraction. Throws std::invalid_argument on a
// bad camera list, std::runtime_error when rendering or encoding fails, naming the file.
double record_episode_video(sim::FetchEnv& env, const VideoPolicy& policy, int episodes,
                            std::uint64_t seed, std::optional<double> reset_rejection,
                            const VideoSettings& settings, const std::string& path,
                            const std::function<void()>& on_reset = {});

}  // namespace nsr::experiments
