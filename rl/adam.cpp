#include "rl/adam.h"

#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

namespace nsr::rl {

Adam::Adam(Eigen::Index parameter_count, AdamSettings settings)
    : settings_(settings),
      first_moment_(Vector::Zero(parameter_count)),
      second_moment_(Vector::Zero(parameter_count)) {}

void Adam::update_slice(Eigen::Index offset, VectorRef parameters, ConstVectorRef gradients) {
  const Eigen::Index n = gradients.size();
  if (parameters.size() != n || offset < 0 || offset + n > first_moment_.size())
    throw std::invalid_argument("Adam::update_slice: slice [" + std::to_string(offset) + ", " +
                                std::to_string(offset + n) + ") does not fit a block of " +
                                std::to_string(first_moment_.size()) + " parameters");
  if (step_count_ == 0) throw std::logic_error("Adam::update_slice before begin_step");
  // PyTorch computes the bias corrections in double and the update in float.
  const double t = double(step_count_);
  const double bias_correction1 = 1.0 - std::pow(settings_.beta1, t);
  const double bias_correction2 = 1.0 - std::pow(settings_.beta2, t);
  const float step_size = float(double(settings_.learning_rate) / bias_correction1);
  const float sqrt_correction2 = float(std::sqrt(bias_correction2));
  // The decays and their complements rounded to float from double, as torch's scalar arguments.
  const float b1 = float(settings_.beta1), one_minus_b1 = float(1.0 - settings_.beta1);
  const float b2 = float(settings_.beta2), one_minus_b2 = float(1.0 - settings_.beta2);
  const float eps = settings_.epsilon;
  auto m = first_moment_.segment(offset, n).array();
  auto v = second_moment_.segment(offset, n).array();
  const auto g = gradients.array();
  m = b1 * m + one_minus_b1 * g;
  v = b2 * v + one_minus_b2 * g.square();
  parameters.array() -= step_size * m / (v.sqrt() / sqrt_correction2 + eps);
}

void Adam::step(VectorRef parameters, ConstVectorRef gradients) {
  begin_step();
  update_slice(0, parameters, gradients);
}

void Adam::save(std::ostream& out) const {
  const std::int64_t size = first_moment_.size();
  out.write(reinterpret_cast<const char*>(&step_count_), sizeof step_count_);
  out.write(reinterpret_cast<const char*>(&size), sizeof size);
  out.write(reinterpret_cast<const char*>(first_moment_.data()), size * sizeof(float));
  out.write(reinterpret_cast<const char*>(second_moment_.data()), size * sizeof(float));
}

void Adam::load(std::istream& in) {
  std::int64_t step_count = 0, size = 0;
  in.read(reinterpret_cast<char*>(&step_count), sizeof step_count);
  in.read(reinterpret_cast<char*>(&size), sizeof size);
  if (!in) throw std::runtime_error("Adam state: stream ends early");
  if (size != first_moment_.size())
    throw std::runtime_error("Adam state: " + std::to_string(size) + " parameters, expected " +
                             std::to_string(first_moment_.size()));
  Vector m(size), v(size);
  in.read(reinterpret_cast<char*>(m.data()), size * sizeof(float));
  in.read(reinterpret_cast<char*>(v.data()), size * sizeof(float));
  if (!in) throw std::runtime_error("Adam state: stream ends early");
  step_count_ = step_count;
  first_moment_ = m;
  second_moment_ = v;
}

}  // namespace nsr::rl
