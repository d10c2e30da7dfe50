#include "python/bindings/policy_binding.h"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "python/bindings/array_checks.h"
#include "rl/reset_with_rejection.h"

namespace nsr::python {

namespace py = pybind11;

PythonPolicy::PythonPolicy(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) {
    PyErr_SetString(PyExc_FileNotFoundError, ("no such checkpoint or run folder: " + path).c_str());
    throw py::error_already_set();
  }
  {
    py::gil_scoped_release release;
    policy_ = experiments::load_trained_policy(path);
  }
  observation_.observation = Eigen::VectorXd::Zero(observation_size());
  observation_.achieved_goal = Eigen::VectorXd::Zero(goal_size());
  observation_.desired_goal = Eigen::VectorXd::Zero(goal_size());
  action_ = Eigen::VectorXd::Zero(action_size());
}

py::array_t<double> PythonPolicy::act(const py::object& observation,
                                      const py::object& desired_goal) {
  const DoubleArray o = DoubleArray::ensure(observation);
  const DoubleArray g = DoubleArray::ensure(desired_goal);
  if (!o || !g) throw std::invalid_argument(path_ + ": the policy takes arrays");
  const int osize = observation_size(), gsize = goal_size(), asize = action_size();
  const bool batched = o.ndim() == 2;
  const py::ssize_t rows = batched ? o.shape(0) : 1;
  const bool fits =
      batched ? (g.ndim() == 2 && o.shape(1) == osize && g.shape(0) == rows && g.shape(1) == gsize)
              : (o.ndim() == 1 && g.ndim() == 1 && o.shape(0) == osize && g.shape(0) == gsize);
  if (!fits)
    throw std::invalid_argument(path_ + ": observation " + shape_text(o) + " and desired_goal " +
                                shape_text(g) + ", expected (" + std::to_string(osize) +
                                ",) and (" + std::to_string(gsize) + ",), or (N, " +
                                std::to_string(osize) + ") and (N, " + std::to_string(gsize) + ")");
  for (py::ssize_t k = 0; k < o.size(); ++k)
    if (!std::isfinite(o.data()[k]))
      throw std::invalid_argument(path_ + ": the observation has a non-finite value");
  for (py::ssize_t k = 0; k < g.size(); ++k)
    if (!std::isfinite(g.data()[k]))
      throw std::invalid_argument(path_ + ": the desired_goal has a non-finite value");
  py::array_t<double> actions =
      batched ? py::array_t<double>({rows, py::ssize_t(asize)}) : py::array_t<double>(asize);
  double* out = actions.mutable_data();
  const double* odata = o.data();
  const double* gdata = g.data();
  py::gil_scoped_release release;
  std::lock_guard lock(mutex_);
  for (py::ssize_t r = 0; r < rows; ++r) {
    std::copy(odata + r * osize, odata + (r + 1) * osize, observation_.observation.data());
    std::copy(gdata + r * gsize, gdata + (r + 1) * gsize, observation_.desired_goal.data());
    policy_.trainer->act(observation_, action_);
    std::copy(action_.data(), action_.data() + asize, out + r * asize);
  }
  return actions;
}

void bind_policy(py::module_& module) {
  // The bound on one episode's rejected resets that training and `nsr eval` share.
  module.attr("MAX_RESETS_PER_EPISODE") = nsr::rl::kMaxResetsPerEpisode;
  py::class_<PythonPolicy>(module, "Policy",
                           "The deterministic policy of a run trained by nsr train.")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def("act", &PythonPolicy::act, py::arg("observation"), py::arg("desired_goal"))
      .def_property_readonly("task", &PythonPolicy::task)
      .def_property_readonly("reset_rejection", &PythonPolicy::reset_rejection)
      .def_property_readonly("observation_size", &PythonPolicy::observation_size)
      .def_property_readonly("goal_size", &PythonPolicy::goal_size)
      .def_property_readonly("action_size", &PythonPolicy::action_size)
      .def_property_readonly("path", &PythonPolicy::path);
}

}  // namespace nsr::python
