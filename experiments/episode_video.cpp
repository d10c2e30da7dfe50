#include "experiments/episode_video.h"

#include <stdexcept>

#include "render/camera.h"
#include "render/scene_renderer.h"
#include "render/video_encoder.h"
#include "sim/fetch_env.h"

namespace nsr::experiments {

double record_episode_video(sim::FetchEnv& env, const VideoPolicy& policy, int episodes,
                            std::uint64_t seed, std::optional<double> reset_rejection,
                            const VideoSettings& settings, const std::string& path,
                            const std::function<void()>& on_reset) {
  const render::Camera camera = render::Camera::named(settings.camera);
  render::SceneRenderer renderer;
  render::VideoEncoder encoder(path, settings.width, settings.height, settings.fps);
  Eigen::VectorXd action = Eigen::VectorXd::Zero(env.spec().action_size);
  int successes = 0;
  for (int e = 0; e < episodes; ++e) {
    const rl::GoalObservation* observation = &env.reset(seed + std::uint64_t(e));
    if (reset_rejection)
      while ((observation->achieved_goal - observation->desired_goal).norm() <= *reset_rejection)
        observation = &env.reset();
    if (on_reset) on_reset();
    encoder.add_frame(
        renderer.render(env.scene_snapshot(), camera, settings.width, settings.height));
    double success = 0.0;
    for (int t = 0; t < env.spec().max_episode_steps; ++t) {
      policy(*observation, action);
      const rl::StepResult& result = env.step(action);
      observation = &result.observation;
      success = result.is_success;
      encoder.add_frame(
          renderer.render(env.scene_snapshot(), camera, settings.width, settings.height));
    }
    if (success > 0.5) ++successes;
  }
  encoder.finish();
  return episodes > 0 ? double(successes) / episodes : 0.0;
}

}  // namespace nsr::experiments
