#pragma once
// nsr_bullet._core.VectorEnv: N environments of one task (sim::VectorEnv) stepped on C++ threads
// with the GIL released. Its results live in numpy arrays made once and written in place by
// every reset and step (no Python object per env and step); Gymnasium's next-step autoreset:
// an env whose episode ended at one step is reset, its action unused, at the next.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sim/vector_env.h"

namespace nsr::python {

class PythonVectorEnv {
 public:
  // num_envs environments of `id` on num_threads threads (capped at num_envs). Throws
  // std::invalid_argument (ValueError) for an unknown id or counts below 1.
  PythonVectorEnv(const std::string& id, int num_envs, int num_threads);

  // Resets every env (env i from seed + i when a seed is given) and fills the arrays.
  void reset(const pybind11::object& seed);
  // Steps every env with its row of `actions` (num_envs x 4; clipped to [-1, 1]), or resets
  // it if its episode ended at the previous step, and fills the arrays. A wrong shape or a
  // non-finite value is a ValueError and changes nothing.
  void step(const pybind11::object& actions);

  // Rewards of goal pairs of the task (goal_rewards, through env 0).
  pybind11::array_t<double> compute_reward(const pybind11::object& achieved,
                                           const pybind11::object& desired) const;

  int num_envs() const { return vector_->num_envs(); }
  int num_threads() const { return vector_->num_threads(); }
  const std::string& id() const { return id_; }
  int observation_size() const { return vector_->spec().observation_size; }
  int action_size() const { return vector_->spec().action_size; }
  int max_episode_steps() const { return vector_->spec().max_episode_steps; }

  // The arrays, the same objects for the env's whole life.
  pybind11::array_t<double> observation, achieved_goal, desired_goal, reward, is_success;
  pybind11::array_t<bool> terminated, truncated;

 private:
  // Copies every env's state into the arrays (the GIL may be released), then marks the envs
  // whose episode ended for a reset at the next step. `autoreset`: after a step, in which the
  // envs marked before were reset instead.
  void fill_arrays(bool autoreset);

  std::string id_;
  std::unique_ptr<sim::VectorEnv> vector_;
  Eigen::MatrixXd actions_;          // action_size x num_envs
  std::vector<char> reset_instead_;  // env i's episode ended at the last step
  // Held (with the GIL released first) by reset and step: Python threads sharing one vector
  // env take turns.
  std::mutex mutex_;
  // Raw pointers into the arrays, for writing them with the GIL released.
  double *observation_data_, *achieved_data_, *desired_data_, *reward_data_, *success_data_;
  bool *terminated_data_, *truncated_data_;
};

// Registers VectorEnv in the module.
void bind_vector_env(pybind11::module_& module);

}  // namespace nsr::python
