#pragma once
// nsr_bullet._core.FetchEnv: one Fetch task (sim::FetchEnv) for Python, stepped with the GIL
// released, its observations as new float64 numpy arrays, frames from the project's OSMesa
// renderer (in a build with rendering, experiments/rendering.h). The Gymnasium layer
// (nsr_bullet/envs.py) wraps it.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "experiments/rendering.h"
#include "render/camera.h"
#include "sim/fetch_env.h"

namespace nsr::render {
class SceneRenderer;
}

namespace nsr::python {

// Safe to share between Python threads: calls take turns on one env.
class PythonFetchEnv {
 public:
  // The task `id` (FetchReach, FetchPush, FetchPickAndPlace, FetchSlide, each optionally with
  // the suffix Dense) and the frames render() draws. Throws std::invalid_argument (ValueError)
  // for an unknown id, a size below 1 or an unknown camera name.
  PythonFetchEnv(const std::string& id, int render_width, int render_height,
                 const std::string& camera);
  ~PythonFetchEnv();

  // reset(seed, object_xy, goal, gripper_xy) -> (observation, achieved_goal, desired_goal):
  // the C++ env's reset with its overrides (None: sampled); the seed restarts the env's stream.
  pybind11::tuple reset(const pybind11::object& seed, const pybind11::object& object_xy,
                        const pybind11::object& goal, const pybind11::object& gripper_xy);
  // reset_with_rejection(seed, distance) -> (observation, achieved_goal, desired_goal): the
  // reset that training and `nsr eval` start their episodes with (rl/reset_with_rejection.h):
  // reset(seed), then again while the achieved goal lies within `distance` (None: no rejection)
  // of the desired one; RuntimeError when no goal clears it within the bound.
  pybind11::tuple reset_with_rejection(const pybind11::object& seed,
                                       std::optional<double> distance);
  // step(action) -> (observation, achieved_goal, desired_goal, reward, is_success, truncated).
  // The action (4 numbers) is clipped to [-1, 1] by the env; a wrong shape or a non-finite
  // value is a ValueError.
  pybind11::tuple step(const pybind11::object& action);
  // Rewards of goal pairs (goal_rewards): the C++ env's own reward, pair by pair.
  pybind11::array_t<double> compute_reward(const pybind11::object& achieved,
                                           const pybind11::object& desired) const;
  // The current scene as an RGB uint8 array (height, width, 3). In a build without rendering
  // it throws experiments::NoRenderingError (RuntimeError: "FetchPush: render(): this build has
  // no rendering (configured with -DNSR_WITH_RENDER=OFF); reconfigure with ...").
  pybind11::array_t<std::uint8_t> render();

  const std::string& id() const { return env_->config().id; }
  int observation_size() const { return env_->spec().observation_size; }
  int action_size() const { return env_->spec().action_size; }
  int max_episode_steps() const { return env_->spec().max_episode_steps; }
  int elapsed_steps() const { return env_->elapsed_steps(); }
  bool dense_reward() const { return env_->config().dense_reward; }
  int render_width() const { return render_width_; }
  int render_height() const { return render_height_; }

 private:
  // The observation's three parts as new numpy arrays (with mutex_ held).
  pybind11::tuple observation_arrays() const;

  std::unique_ptr<sim::FetchEnv> env_;
  // Held (with the GIL released first, never the other way round) by every call that uses
  // env_ or renderer_: Python threads sharing one env take turns instead of racing.
  mutable std::mutex mutex_;
  int render_width_;
  int render_height_;
  render::Camera camera_;
#if NSR_WITH_RENDER
  std::unique_ptr<render::SceneRenderer> renderer_;  // made by the first render()
#endif
};

// Registers FetchEnv in the module.
void bind_fetch_env(pybind11::module_& module);

// Rewards of goal pairs of `env`'s task: `achieved` and `desired` of the same shape (..., 3)
// give an array of the leading shape; anything else is a ValueError naming the shapes.
pybind11::array_t<double> goal_rewards(const sim::FetchEnv& env, const pybind11::object& achieved,
                                       const pybind11::object& desired);

// A copy of an Eigen vector as a new float64 numpy array.
pybind11::array_t<double> to_array(const Eigen::VectorXd& vector);

}  // namespace nsr::python
