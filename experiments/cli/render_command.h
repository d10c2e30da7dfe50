#pragma once
// `nsr render CHECKPOINT|RUN_DIR [--episodes N] [--seed S] [--camera NAME[,NAME...]]
// [--size WxH] [--caption] --out FILE.mp4` and `nsr render --env ENV --policy scripted|random
// ...`: episodes of a trained (deterministic) or scripted/random policy, rendered off-screen into
// an MP4 video per camera (H.264, yuv420p, 25 fps, 51 frames per episode: the state after reset,
// then one per step). The episodes are simulated once and seen by every camera: the first
// camera's video goes to FILE.mp4, each other's to FILE-<camera>.mp4. --caption draws the task,
// episode, step and success on every frame.

#include <iosfwd>
#include <optional>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// The arguments of `nsr render` as typed.
struct RenderArguments {
  std::optional<std::string> checkpoint;  // CHECKPOINT or RUN_DIR (a trained policy)
  std::optional<std::string> env;         // --env ENV (with --policy, without a checkpoint)
  std::string policy = "scripted";        // --policy scripted|random
  std::string episodes = "1";             // --episodes N
  std::string seed = "1000000";           // --seed S: episode e is reset with S + e
  std::string camera = "default";         // --camera default|front|side|top, or a list a,b
  std::string size = "640x480";           // --size WxH (even)
  bool caption = false;                   // --caption: task, episode, step, success on frames
  std::string out;                        // --out FILE.mp4
};

// The command's one-line description in `nsr --help` (also that of its refusal in a build
// without rendering, cli/no_rendering_command.h).
inline constexpr const char* kRenderSummary =
    "Render episodes of a trained (or scripted/random) policy to an MP4 video";

// Adds the `render` subcommand to `app`, binding its options to `args`.
CLI::App* add_render_command(CLI::App& app, RenderArguments& args);

// Runs `nsr render`: prints "wrote FILE[, FILE-<camera>...] (N episodes, F frames, success_rate
// X)" (F frames in each video). Throws UsageError on bad values (a camera list with an unknown
// name or a name twice included) and std::runtime_error when the checkpoint, OSMesa or the
// encoder fails.
int run_render_command(const RenderArguments& args, std::ostream& out);

}  // namespace nsr::cli
