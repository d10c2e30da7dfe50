#include "rl/random.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace nsr::rl {

double Random::normal() {
  // 1 - u lies in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::string Random::save() const {
  std::ostringstream out;
  out << engine_;
  return out.str();
}

void Random::restore(const std::string& state) {
  std::istringstream in(state);
  std::mt19937_64 engine;
  in >> engine;
  if (in.fail()) throw std::invalid_argument("not a saved random state");
  engine_ = engine;
}

}  // namespace nsr::rl
