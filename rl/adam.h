#pragma once
// Adam with PyTorch's semantics (torch.optim.Adam, no weight decay, no amsgrad):
//   m <- b1 m + (1 - b1) g,  v <- b2 v + (1 - b2) g^2,
//   p <- p - (lr / (1 - b1^t)) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
// One Adam owns the moments of one flat parameter block; layers update their slices of it.

#include <cstdint>
#include <iosfwd>

#include "rl/tensor.h"

namespace nsr::rl {

// Adam's hyperparameters (PyTorch's defaults but the learning rate, which callers set).
struct AdamSettings {
  float learning_rate = 1e-3f;  // lr
  double beta1 = 0.9;           // first-moment decay (double, as PyTorch's Python floats)
  double beta2 = 0.999;         // second-moment decay
  float epsilon = 1e-8f;        // added to the bias-corrected RMS
};

// The optimiser state of one parameter block: both moments and the step count.
class Adam {
 public:
  // Moments for `parameter_count` parameters, all zero, step count 0.
  Adam(Eigen::Index parameter_count, AdamSettings settings);

  // Starts one optimiser step (increments the step count used by the bias corrections); every
  // slice of the block is then updated once with `update_slice`.
  void begin_step() { ++step_count_; }
  // Updates parameters [offset, offset + gradients.size()) of the block from their gradients.
  void update_slice(Eigen::Index offset, VectorRef parameters, ConstVectorRef gradients);
  // One whole step on the block: begin_step, then update_slice over everything.
  void step(VectorRef parameters, ConstVectorRef gradients);

  // Accessors (tests, checkpoints).
  const AdamSettings& settings() const { return settings_; }
  std::int64_t step_count() const { return step_count_; }
  const Vector& first_moment() const { return first_moment_; }
  const Vector& second_moment() const { return second_moment_; }

  // Binary state (step count and moments) for checkpoints; `load` throws std::runtime_error on
  // a size mismatch or a short stream.
  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  AdamSettings settings_;        // hyperparameters
  std::int64_t step_count_ = 0;  // t
  Vector first_moment_;          // m
  Vector second_moment_;         // v
};

}  // namespace nsr::rl
