#pragma once
// The error a training run stops with when a value turns non-finite (a diverging learner): a
// loss, a network's parameters, an action the policy emits or an observation it is given.

#include <stdexcept>
#include <string>

namespace nsr::rl {

// std::runtime_error whose one-line message names where the run is (epoch, cycle, update or
// step) and what went non-finite, e.g. "epoch 0, cycle 1, update 3: critic loss is nan".
class NonFiniteError : public std::runtime_error {
 public:
  explicit NonFiniteError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace nsr::rl
