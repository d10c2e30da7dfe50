#include "experiments/cli/render_command.h"

#include <CLI/CLI.hpp>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>
#include <random>

#include "experiments/cli/arguments.h"
#include "experiments/episode_video.h"
#include "experiments/experiment_config.h"
#include "experiments/trained_policy.h"
#include "experiments/video_cameras.h"
#include "rl/trainer.h"
#include "sim/fetch_env.h"
#include "sim/scripted_policy.h"

namespace nsr::cli {

namespace {

// Largest accepted video width or height (pixels).
constexpr int kMaxVideoSize = 4096;

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderArguments& args) {
  CLI::App* render = app.add_subcommand("render", kRenderSummary);
  render->add_option("checkpoint", args.checkpoint, "a run's checkpoint.ckpt or its run folder");
  render->add_option("--env", args.env, "task id, for --policy without a checkpoint");
  render->add_option("--policy", args.policy, "scripted (default) or random, without a checkpoint");
  render->add_option("--episodes", args.episodes, "episodes (default 1)");
  render->add_option("--seed", args.seed, "episode e is reset with seed S + e (default 1000000)");
  render->add_option("--camera", args.camera,
                     "default, front, side or top, or a comma-separated list of them: one video "
                     "per camera of the same episodes, the first to --out F.mp4, each other to "
                     "F-<camera>.mp4");
  render->add_option("--size", args.size, "video size WxH, even (default 640x480)");
  render->add_flag("--caption", args.caption,
                   "draw task, episode, step and success on every frame");
  render->add_option("--out", args.out, "the MP4 to write")->required();
  return render;
}

int run_render_command(const RenderArguments& args, std::ostream& out) {
  const int episodes = parse_integer("--episodes", args.episodes, 1, 10000);
  const int seed = parse_integer("--seed", args.seed, 0, INT_MAX);
  experiments::VideoSettings settings;
  std::tie(settings.width, settings.height) =
      parse_image_size("--size", args.size, 2, kMaxVideoSize, /*even=*/true);
  try {
    settings.cameras = experiments::parse_camera_list(args.camera);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--camera: ") + e.what());
  }
  settings.caption = args.caption;
  if (args.out.empty()) throw UsageError("--out: empty file name");
  if (args.checkpoint && args.env)
    throw UsageError("--env is for --policy without a checkpoint (a run knows its task)");
  if (!args.checkpoint && !args.env)
    throw UsageError("a CHECKPOINT (or RUN_DIR) or --env is needed");

  std::unique_ptr<sim::FetchEnv> env;
  std::unique_ptr<rl::Trainer> trainer;
  std::unique_ptr<sim::ScriptedPolicy> scripted;
  std::mt19937_64 random_actions{std::uint64_t(seed)};
  std::optional<double> reset_rejection;
  experiments::VideoPolicy policy;
  if (args.checkpoint) {
    experiments::TrainedPolicy trained = experiments::load_trained_policy(*args.checkpoint);
    trainer = std::move(trained.trainer);
    const experiments::ExperimentConfig& config = trained.config;
    env = sim::make_fetch_env(config.task);
    reset_rejection = config.reset_rejection;
    policy = [&](const rl::GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action) {
      trainer->act(observation, action);
    };
  } else {
    try {
      env = sim::make_fetch_env(*args.env);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--env: ") + e.what());
    }
    if (args.policy == "scripted") {
      try {
        scripted = sim::make_scripted_policy(env->config().kind);
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--policy scripted: ") + e.what());
      }
      policy = [&](const rl::GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action) {
        action = scripted->act(observation);
      };
    } else if (args.policy == "random") {
      policy = [&](const rl::GoalObservation&, Eigen::Ref<Eigen::VectorXd> action) {
        for (Eigen::Index i = 0; i < action.size(); ++i)
          action[i] = 2.0 * double(random_actions() >> 11) * 0x1.0p-53 - 1.0;
      };
    } else {
      throw UsageError("--policy: expected scripted or random, got '" + args.policy + "'");
    }
  }
  const double success = experiments::record_episode_video(
      *env, policy, episodes, std::uint64_t(seed), reset_rejection, settings, args.out, [&] {
        if (scripted) scripted->reset();
      });
  char counts[128];
  std::snprintf(counts, sizeof counts, " (%d episodes, %d frames%s, success_rate %.4f)\n", episodes,
                episodes * (env->spec().max_episode_steps + 1),
                settings.cameras.size() > 1 ? " each" : "", success);
  out << "wrote " << experiments::camera_video_list(args.out, settings.cameras) << counts;
  return 0;
}

}  // namespace nsr::cli
