#include "python/bindings/vector_env_binding.h"

#include <algorithm>
#include <stdexcept>

#include "python/bindings/array_checks.h"
#include "python/bindings/fetch_env_binding.h"

namespace nsr::python {

namespace py = pybind11;

PythonVectorEnv::PythonVectorEnv(const std::string& id, int num_envs, int num_threads) : id_(id) {
  {
    py::gil_scoped_release release;
    vector_ = std::make_unique<sim::VectorEnv>(id, num_envs, num_threads);
  }
  const rl::GoalEnvSpec& spec = vector_->spec();
  const py::ssize_t n = num_envs;
  observation = py::array_t<double>({n, py::ssize_t(spec.observation_size)});
  achieved_goal = py::array_t<double>({n, py::ssize_t(spec.goal_size)});
  desired_goal = py::array_t<double>({n, py::ssize_t(spec.goal_size)});
  reward = py::array_t<double>(n);
  is_success = py::array_t<double>(n);
  terminated = py::array_t<bool>(n);
  truncated = py::array_t<bool>(n);
  observation_data_ = observation.mutable_data();
  achieved_data_ = achieved_goal.mutable_data();
  desired_data_ = desired_goal.mutable_data();
  reward_data_ = reward.mutable_data();
  success_data_ = is_success.mutable_data();
  terminated_data_ = terminated.mutable_data();
  truncated_data_ = truncated.mutable_data();
  actions_ = Eigen::MatrixXd::Zero(spec.action_size, num_envs);
  reset_instead_.assign(num_envs, 0);
  // Defined contents before the first reset.
  std::fill(observation_data_, observation_data_ + observation.size(), 0.0);
  std::fill(achieved_data_, achieved_data_ + achieved_goal.size(), 0.0);
  std::fill(desired_data_, desired_data_ + desired_goal.size(), 0.0);
  std::fill(reward_data_, reward_data_ + n, 0.0);
  std::fill(success_data_, success_data_ + n, 0.0);
  std::fill(terminated_data_, terminated_data_ + n, false);
  std::fill(truncated_data_, truncated_data_ + n, false);
}

void PythonVectorEnv::fill_arrays(bool autoreset) {
  const rl::GoalEnvSpec& spec = vector_->spec();
  for (int i = 0; i < num_envs(); ++i) {
    const rl::StepResult& r = vector_->result(i);
    const rl::GoalObservation& o = r.observation;
    std::copy(o.observation.data(), o.observation.data() + spec.observation_size,
              observation_data_ + i * spec.observation_size);
    std::copy(o.achieved_goal.data(), o.achieved_goal.data() + spec.goal_size,
              achieved_data_ + i * spec.goal_size);
    std::copy(o.desired_goal.data(), o.desired_goal.data() + spec.goal_size,
              desired_data_ + i * spec.goal_size);
    // An env reset instead of stepped reports reward 0, as Gymnasium's next-step autoreset.
    reward_data_[i] = autoreset && reset_instead_[i] ? 0.0 : r.reward;
    success_data_[i] = r.is_success;
    terminated_data_[i] = r.terminated;
    truncated_data_[i] = r.truncated;
    reset_instead_[i] = r.terminated || r.truncated;
  }
}

void PythonVectorEnv::reset(const py::object& seed) {
  const std::optional<std::uint64_t> s = read_seed(seed, id_ + ": seed");
  py::gil_scoped_release release;
  std::lock_guard lock(mutex_);
  vector_->reset(s);
  fill_arrays(false);
}

void PythonVectorEnv::step(const py::object& actions) {
  const DoubleArray array = DoubleArray::ensure(actions);
  const int n = num_envs(), size = action_size();
  if (!array || array.ndim() != 2 || array.shape(0) != n || array.shape(1) != size)
    throw std::invalid_argument(id_ + ": actions have shape " +
                                (array ? shape_text(array) : std::string("(?)")) + ", expected (" +
                                std::to_string(n) + ", " + std::to_string(size) + ")");
  const double* data = array.data();
  py::gil_scoped_release release;
  std::lock_guard lock(mutex_);  // reset_instead_ and actions_ are shared too
  // Row-major (num_envs, 4) into the column-major 4 x num_envs; sim::VectorEnv checks the values
  // (non-finite: ValueError, nothing stepped) and ignores those of envs reset instead.
  actions_ = Eigen::Map<const Eigen::MatrixXd>(data, size, n);
  vector_->step(actions_, reset_instead_);
  fill_arrays(true);
}

py::array_t<double> PythonVectorEnv::compute_reward(const py::object& achieved,
                                                    const py::object& desired) const {
  return goal_rewards(vector_->env(0), achieved, desired);
}

void bind_vector_env(py::module_& module) {
  py::class_<PythonVectorEnv>(module, "VectorEnv",
                              "N environments of one Fetch task stepped on C++ threads (the C++ "
                              "sim::VectorEnv), results written in place.")
      .def(py::init<const std::string&, int, int>(), py::arg("id"), py::arg("num_envs"),
           py::arg("num_threads") = 1)
      .def("reset", &PythonVectorEnv::reset, py::arg("seed") = py::none())
      .def("step", &PythonVectorEnv::step, py::arg("actions"))
      .def("compute_reward", &PythonVectorEnv::compute_reward, py::arg("achieved_goal"),
           py::arg("desired_goal"))
      .def_property_readonly("id", &PythonVectorEnv::id)
      .def_property_readonly("num_envs", &PythonVectorEnv::num_envs)
      .def_property_readonly("num_threads", &PythonVectorEnv::num_threads)
      .def_property_readonly("observation_size", &PythonVectorEnv::observation_size)
      .def_property_readonly("action_size", &PythonVectorEnv::action_size)
      .def_property_readonly("max_episode_steps", &PythonVectorEnv::max_episode_steps)
      .def_readonly("observation", &PythonVectorEnv::observation)
      .def_readonly("achieved_goal", &PythonVectorEnv::achieved_goal)
      .def_readonly("desired_goal", &PythonVectorEnv::desired_goal)
      .def_readonly("reward", &PythonVectorEnv::reward)
      .def_readonly("is_success", &PythonVectorEnv::is_success)
      .def_readonly("terminated", &PythonVectorEnv::terminated)
      .def_readonly("truncated", &PythonVectorEnv::truncated);
}

}  // namespace nsr::python
