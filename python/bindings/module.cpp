// nsr_bullet._core: the C++ side of the nsr_bullet Python package (python/nsr_bullet/ is the
// Python side). std::invalid_argument becomes ValueError, std::runtime_error RuntimeError.

#include <pybind11/pybind11.h>

#include "python/bindings/fetch_env_binding.h"
#include "python/bindings/policy_binding.h"
#include "python/bindings/vector_env_binding.h"

PYBIND11_MODULE(_core, module) {
  module.doc() = "The Bullet Fetch tasks, vector env and trained policies of nsr-bullet (C++).";
  nsr::python::bind_fetch_env(module);
  nsr::python::bind_vector_env(module);
  nsr::python::bind_policy(module);
}
