#include "python/bindings/fetch_env_binding.h"

#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "python/bindings/array_checks.h"
#include "rl/reset_with_rejection.h"
#if NSR_WITH_RENDER
#include "render/scene_renderer.h"
#endif

namespace nsr::python {

namespace py = pybind11;

py::array_t<double> to_array(const Eigen::VectorXd& vector) {
  py::array_t<double> array(vector.size());
  std::copy(vector.data(), vector.data() + vector.size(), array.mutable_data());
  return array;
}

PythonFetchEnv::PythonFetchEnv(const std::string& id, int render_width, int render_height,
                               const std::string& camera)
    : render_width_(render_width), render_height_(render_height) {
  if (render_width < 1 || render_height < 1)
    throw std::invalid_argument(id + ": render size " + std::to_string(render_width) + " x " +
                                std::to_string(render_height) + " must be at least 1 x 1");
  camera_ = render::Camera::named(camera);
  py::gil_scoped_release release;
  env_ = sim::make_fetch_env(id);
}

PythonFetchEnv::~PythonFetchEnv() = default;

py::tuple PythonFetchEnv::observation_arrays() const {
  const rl::GoalObservation& o = env_->observation();
  return py::make_tuple(to_array(o.observation), to_array(o.achieved_goal),
                        to_array(o.desired_goal));
}

py::tuple PythonFetchEnv::reset(const py::object& seed, const py::object& object_xy,
                                const py::object& goal, const py::object& gripper_xy) {
  const std::string& name = id();
  sim::ResetOverrides overrides;
  if (auto xy = read_point(object_xy, 2, name, "object_xy")) {
    if (!env_->config().has_object)
      throw std::invalid_argument(name + ": object_xy given, but the task has no object");
    overrides.object_xy = Eigen::Vector2d(*xy);
  }
  if (auto p = read_point(goal, 3, name, "goal")) overrides.goal = Eigen::Vector3d(*p);
  if (auto xy = read_point(gripper_xy, 2, name, "gripper_xy"))
    overrides.gripper_xy = Eigen::Vector2d(*xy);
  const std::optional<std::uint64_t> s = read_seed(seed, name + ": seed");
  std::unique_lock lock(mutex_, std::defer_lock);
  {
    py::gil_scoped_release release;
    lock.lock();
    env_->reset(s, overrides);
  }
  return observation_arrays();
}

py::tuple PythonFetchEnv::reset_with_rejection(const py::object& seed,
                                               std::optional<double> distance) {
  const std::optional<std::uint64_t> s = read_seed(seed, id() + ": seed");
  std::unique_lock lock(mutex_, std::defer_lock);
  {
    py::gil_scoped_release release;
    lock.lock();
    rl::reset_with_rejection(*env_, s, distance);
  }
  return observation_arrays();
}

py::tuple PythonFetchEnv::step(const py::object& action) {
  const DoubleArray array = DoubleArray::ensure(action);
  if (!array) throw std::invalid_argument(id() + ": action must be an array of 4 numbers");
  Eigen::Vector4d a;  // every Fetch task's action size: no allocation per step
  read_vector(array, action_size(), id(), "action", a);
  const rl::StepResult* result = nullptr;
  std::unique_lock lock(mutex_, std::defer_lock);
  {
    py::gil_scoped_release release;
    lock.lock();
    result = &env_->step(a);
  }
  const rl::GoalObservation& o = result->observation;
  return py::make_tuple(to_array(o.observation), to_array(o.achieved_goal),
                        to_array(o.desired_goal), result->reward, result->is_success,
                        result->truncated);
}

py::array_t<double> goal_rewards(const sim::FetchEnv& env, const py::object& achieved,
                                 const py::object& desired) {
  const std::string& id = env.config().id;
  const DoubleArray a = DoubleArray::ensure(achieved);
  const DoubleArray d = DoubleArray::ensure(desired);
  if (!a || !d) throw std::invalid_argument(id + ": compute_reward takes two arrays of goals");
  const std::string shapes = shape_text(a) + " and " + shape_text(d);
  if (a.ndim() < 1 || a.shape(a.ndim() - 1) != 3)
    throw std::invalid_argument(id + ": compute_reward: goals of shape " + shapes +
                                ", expected (..., 3)");
  if (a.ndim() != d.ndim() || !std::equal(a.shape(), a.shape() + a.ndim(), d.shape()))
    throw std::invalid_argument(id + ": compute_reward: goals of different shapes " + shapes);
  const py::ssize_t count = a.size() / 3;
  // Goals as 3 x count column-major matrices (the C++ env's layout): row-major (count, 3).
  const Eigen::Map<const Eigen::MatrixXd> achieved_goals(a.data(), 3, count);
  const Eigen::Map<const Eigen::MatrixXd> desired_goals(d.data(), 3, count);
  std::vector<py::ssize_t> leading(a.shape(), a.shape() + a.ndim() - 1);
  py::array_t<double> rewards(leading);
  Eigen::Map<Eigen::VectorXd> out(rewards.mutable_data(), count);
  env.compute_reward(achieved_goals, desired_goals, out);  // reads the task config only
  return rewards;
}

py::array_t<double> PythonFetchEnv::compute_reward(const py::object& achieved,
                                                   const py::object& desired) const {
  return goal_rewards(*env_, achieved, desired);
}

py::array_t<std::uint8_t> PythonFetchEnv::render() {
#if NSR_WITH_RENDER
  render::Image image;
  {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    if (!renderer_) renderer_ = std::make_unique<render::SceneRenderer>();
    renderer_->render(env_->scene_snapshot(), camera_, render_width_, render_height_, image);
  }
  py::array_t<std::uint8_t> frame(
      {py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(3)});
  std::memcpy(frame.mutable_data(), image.rgb.data(), image.rgb.size());
  return frame;
#else
  throw experiments::NoRenderingError(id() + ": render()");
#endif
}

void bind_fetch_env(py::module_& module) {
  py::class_<PythonFetchEnv>(module, "FetchEnv",
                             "One Fetch task of the Bullet simulator (the C++ sim::FetchEnv).")
      .def(py::init<const std::string&, int, int, const std::string&>(), py::arg("id"),
           py::arg("render_width") = 480, py::arg("render_height") = 480,
           py::arg("camera") = "default")
      .def("reset", &PythonFetchEnv::reset, py::arg("seed") = py::none(),
           py::arg("object_xy") = py::none(), py::arg("goal") = py::none(),
           py::arg("gripper_xy") = py::none(),
           "reset(seed=None, object_xy=None, goal=None, gripper_xy=None) -> (observation, "
           "achieved_goal, desired_goal)")
      .def("reset_with_rejection", &PythonFetchEnv::reset_with_rejection, py::arg("seed"),
           py::arg("distance"),
           "reset_with_rejection(seed, distance) -> (observation, achieved_goal, desired_goal)")
      .def("step", &PythonFetchEnv::step, py::arg("action"),
           "step(action) -> (observation, achieved_goal, desired_goal, reward, is_success, "
           "truncated)")
      .def("compute_reward", &PythonFetchEnv::compute_reward, py::arg("achieved_goal"),
           py::arg("desired_goal"))
      .def("render", &PythonFetchEnv::render)
      .def_property_readonly("id", &PythonFetchEnv::id)
      .def_property_readonly("observation_size", &PythonFetchEnv::observation_size)
      .def_property_readonly("action_size", &PythonFetchEnv::action_size)
      .def_property_readonly("max_episode_steps", &PythonFetchEnv::max_episode_steps)
      .def_property_readonly("elapsed_steps", &PythonFetchEnv::elapsed_steps)
      .def_property_readonly("dense_reward", &PythonFetchEnv::dense_reward)
      .def_property_readonly("render_width", &PythonFetchEnv::render_width)
      .def_property_readonly("render_height", &PythonFetchEnv::render_height);
}

}  // namespace nsr::python
