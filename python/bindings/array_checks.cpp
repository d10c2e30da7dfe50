#include "python/bindings/array_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace nsr::python {

namespace py = pybind11;

std::string shape_text(const py::array& array) {
  std::ostringstream text;
  text << '(';
  for (py::ssize_t d = 0; d < array.ndim(); ++d) text << (d ? ", " : "") << array.shape(d);
  text << (array.ndim() == 1 ? ",)" : ")");
  return text.str();
}

void read_vector(const DoubleArray& array, int size, const std::string& task, const char* what,
                 Eigen::Ref<Eigen::VectorXd> vector) {
  if (array.ndim() != 1 || array.shape(0) != size)
    throw std::invalid_argument(task + ": " + what + " has shape " + shape_text(array) +
                                ", expected (" + std::to_string(size) + ",)");
  std::copy(array.data(), array.data() + size, vector.data());
}

std::optional<Eigen::VectorXd> read_point(const py::object& value, int size,
                                          const std::string& task, const char* what) {
  if (value.is_none()) return std::nullopt;
  const DoubleArray array = DoubleArray::ensure(value);
  if (!array)
    throw std::invalid_argument(task + ": " + what + " must be a sequence of " +
                                std::to_string(size) + " numbers");
  Eigen::VectorXd point(size);
  read_vector(array, size, task, what, point);
  for (int k = 0; k < size; ++k) {
    if (!std::isfinite(point[k])) {
      std::ostringstream text;
      text << task << ": " << what << " has a non-finite value (component " << k << " is "
           << point[k] << ")";
      throw std::invalid_argument(text.str());
    }
  }
  return point;
}

std::optional<std::uint64_t> read_seed(const py::object& seed, const std::string& what) {
  if (seed.is_none()) return std::nullopt;
  if (!py::isinstance<py::int_>(seed) || py::isinstance<py::bool_>(seed))
    throw std::invalid_argument(what + " must be None or a non-negative int, not " +
                                std::string(py::str(py::type::of(seed).attr("__name__"))));
  const py::int_ value = seed.cast<py::int_>();
  if (value < py::int_(0) || value > py::int_(std::numeric_limits<std::uint64_t>::max()))
    throw std::invalid_argument(what + " must be in [0, 2^64), not " + std::string(py::str(seed)));
  return value.cast<std::uint64_t>();
}

}  // namespace nsr::python
