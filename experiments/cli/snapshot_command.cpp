// `nsr snapshot`: one rendered frame of a Fetch task (see snapshot_command.h).

#include "experiments/cli/snapshot_command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <climits>
#include <cstdint>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "experiments/cli/arguments.h"
#include "render/camera.h"
#include "render/png_writer.h"
#include "render/scene_renderer.h"
#include "sim/fetch_env.h"
#include "sim/fetch_task.h"

namespace nsr::cli {
namespace {

// Largest accepted width or height (pixels).
constexpr int kMaxSnapshotSize = 8192;

// Checks that `id` is a known task id; throws UsageError listing them.
void check_env(const std::string& id) {
  const std::vector<std::string> ids = sim::FetchTaskConfig::ids();
  if (std::find(ids.begin(), ids.end(), id) != ids.end()) return;
  std::string list;
  for (const std::string& known : ids) list += (list.empty() ? "" : ", ") + known;
  throw UsageError("--env: unknown environment '" + id + "' (expected one of " + list + ")");
}

// The camera named `name`; throws UsageError listing the names.
render::Camera camera_of(const std::string& name) {
  try {
    return render::Camera::named(name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--camera: ") + e.what());
  }
}

}  // namespace

CLI::App* add_snapshot_command(CLI::App& app, SnapshotArguments& args) {
  CLI::App* snapshot = app.add_subcommand("snapshot", kSnapshotSummary);
  snapshot
      ->add_option("--env", args.env,
                   "Task id: FetchReach, FetchPush, FetchPickAndPlace or FetchSlide, optionally "
                   "with the suffix Dense")
      ->type_name("ENV")
      ->required();
  snapshot->add_option("--seed", args.seed, "Reset seed")->type_name("S")->capture_default_str();
  snapshot->add_option("--camera", args.camera, "default, front, side or top")
      ->type_name("NAME")
      ->capture_default_str();
  snapshot->add_option("--size", args.size, "Image size in pixels")
      ->type_name("WxH")
      ->capture_default_str();
  snapshot->add_option("--out", args.out, "The PNG to write")->type_name("FILE.png")->required();
  return snapshot;
}

int run_snapshot_command(const SnapshotArguments& args, std::ostream& out) {
  check_env(args.env);
  const int seed = parse_integer("--seed", args.seed, 0, INT_MAX);
  const render::Camera camera = camera_of(args.camera);
  const auto [width, height] = parse_image_size("--size", args.size, 1, kMaxSnapshotSize);
  if (args.out.empty()) throw UsageError("--out: empty file name");

  const std::unique_ptr<sim::FetchEnv> env = sim::make_fetch_env(args.env);
  env->reset(static_cast<std::uint64_t>(seed));
  render::SceneRenderer renderer;
  const render::Image image = renderer.render(env->scene_snapshot(), camera, width, height);
  render::write_png(image, args.out);
  out << "wrote " << args.out << " (" << width << "x" << height << ")\n";
  return 0;
}

}  // namespace nsr::cli
