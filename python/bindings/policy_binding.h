#pragma once
// nsr_bullet._core.Policy: the deterministic policy of a run trained by `nsr train`
// (experiments::load_trained_policy), acting on one observation or a batch, with the GIL
// released.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <mutex>
#include <optional>
#include <string>

#include "experiments/trained_policy.h"

namespace nsr::python {

class PythonPolicy {
 public:
  // The policy of `path`: a run folder or its checkpoint.ckpt. A missing path is a
  // FileNotFoundError; a checkpoint that does not fit its run's config a RuntimeError.
  explicit PythonPolicy(const std::string& path);

  // act(observation, desired_goal) -> action(s): `observation` (observation_size,) and
  // `desired_goal` (3,) give one action (4,); (N, observation_size) and (N, 3) give (N, 4).
  pybind11::array_t<double> act(const pybind11::object& observation,
                                const pybind11::object& desired_goal);

  const std::string& task() const { return policy_.config.task; }
  std::optional<double> reset_rejection() const { return policy_.config.reset_rejection; }
  int observation_size() const { return spec().observation_size; }
  int goal_size() const { return spec().goal_size; }
  int action_size() const { return spec().action_size; }
  const std::string& path() const { return path_; }

 private:
  const rl::GoalEnvSpec& spec() const { return policy_.trainer->env_spec(); }

  std::string path_;
  experiments::TrainedPolicy policy_;
  std::mutex mutex_;                 // held by act (with the GIL released first)
  rl::GoalObservation observation_;  // one row of the batch
  Eigen::VectorXd action_;
};

// Registers Policy in the module.
void bind_policy(pybind11::module_& module);

}  // namespace nsr::python
