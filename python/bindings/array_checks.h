#pragma once
// Checks and conversions of the numpy arrays that Python passes to the bindings. Every failure
// is a std::invalid_argument (Python's ValueError) with a one-line message naming the task and
// the argument.

#include <pybind11/numpy.h>

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

namespace nsr::python {

// A float64 array in C order (numpy converts float32 and integer arrays to it).
using DoubleArray =
    pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

// The shape of an array as numpy prints it: "(4,)", "(2, 4)".
std::string shape_text(const pybind11::array& array);

// Copies a vector of shape (size,) into `vector`; throws when the shape is not (size,), naming
// the task and the argument ("FetchPush: action"; the text is made only then). The values are
// not checked: the C++ env refuses a non-finite action itself.
void read_vector(const DoubleArray& array, int size, const std::string& task, const char* what,
                 Eigen::Ref<Eigen::VectorXd> vector);

// An xy or xyz override of a reset (shape (size,), every value finite), or nothing for None.
std::optional<Eigen::VectorXd> read_point(const pybind11::object& value, int size,
                                          const std::string& task, const char* what);

// A Gymnasium seed: None, or a Python int in [0, 2^64).
std::optional<std::uint64_t> read_seed(const pybind11::object& seed, const std::string& what);

}  // namespace nsr::python
