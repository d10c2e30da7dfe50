#pragma once
// Evaluation videos: episodes of a policy on a Fetch task, every state rendered off-screen
// (render/) and encoded into one MP4 (H.264, yuv420p, 25 fps): 51 frames per 50-step episode,
// the state after reset first. Used by `nsr render` and by training's video schedule.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "rl/goal_env.h"

namespace nsr::sim {
class FetchEnv;
}  // namespace nsr::sim

namespace nsr::experiments {

// The action of a policy for an observation.
using VideoPolicy =
    std::function<void(const rl::GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action)>;

// How the video looks.
struct VideoSettings {
  std::string camera = "default";  // render::Camera::named: default, front, side, top
  int width = 640;                 // pixels (even)
  int height = 480;                // pixels (even)
  int fps = 25;                    // one frame per env step
};

// Records `episodes` episodes of `policy` on `env` (episode e reset with seed + e, again while
// ||ag - g|| <= reset_rejection) into the MP4 `path` (written in full or not at all). Returns
// the fraction of episodes that succeeded at their last step. `on_reset` (if any) is called
// after each episode's reset (a scripted policy restarts there). Throws std::runtime_error when
// rendering (OSMesa) or encoding fails, naming the file.
double record_episode_video(sim::FetchEnv& env, const VideoPolicy& policy, int episodes,
                            std::uint64_t seed, std::optional<double> reset_rejection,
                            const VideoSettings& settings, const std::string& path,
                            const std::function<void()>& on_reset = {});

}  // namespace nsr::experiments
