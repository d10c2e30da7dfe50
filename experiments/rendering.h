#pragma once
// Whether this build has rendering. The CMake option NSR_WITH_RENDER (default ON) builds
// render/ (OSMesa, FFmpeg and libpng) and with it every picture and video: `nsr snapshot`,
// `nsr render`, training's evaluation videos (experiments/episode_video) and the Python
// package's render(). A build configured with -DNSR_WITH_RENDER=OFF (e.g. for training on a
// headless cluster without those libraries) has none of them, only the camera geometry and names
// of render/camera (which configs and options are checked against); there each of them refuses
// with one line: kNoRenderingReason, and a config that asks for videos is refused before
// training starts (check_config_renderable).
//
// NSR_WITH_RENDER is a compile definition (1 or 0) of the nsr_experiments target, public, so
// every target linked to it sees the same value as the library.

#include <stdexcept>
#include <string>

#include "experiments/experiment_config.h"

#if !defined(NSR_WITH_RENDER)
#error "NSR_WITH_RENDER is not defined: link the nsr_experiments target, which defines it"
#endif

namespace nsr::experiments {

// Whether this build has rendering (render/ built: NSR_WITH_RENDER=ON).
inline constexpr bool kRenderingBuilt = NSR_WITH_RENDER != 0;

// Why something that needs rendering cannot run in a build without it, and what to do: "this
// build has no rendering (configured with -DNSR_WITH_RENDER=OFF); reconfigure with
// -DNSR_WITH_RENDER=ON to make images and videos".
extern const char* const kNoRenderingReason;

// Thrown by what needs rendering in a build without it. what(): kNoRenderingReason, after
// "<what>: " when `what` is not empty ("FetchPush: render(): this build has no rendering ...").
class NoRenderingError : public std::runtime_error {
 public:
  // The error of `what` (may be empty: the reason alone).
  explicit NoRenderingError(const std::string& what = "");
};

// Throws ConfigError when `config` asks for what this build cannot make: in a build without
// rendering, evaluation videos (video_every_epochs > 0), one line naming the key and its file
// ("FILE: key 'video_every_epochs': 5 asks for evaluation videos, but this build has no
// rendering (configured with -DNSR_WITH_RENDER=OFF); set video_every_epochs: 0 to train without
// videos, or reconfigure with -DNSR_WITH_RENDER=ON"). Does nothing in a build with rendering.
// Training calls it before it writes anything (TrainingRun, plan_sweep).
void check_config_renderable(const ExperimentConfig& config);

}  // namespace nsr::experiments
