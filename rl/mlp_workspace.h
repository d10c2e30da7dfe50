#pragma once
// The buffers of one network's passes over at most `max_batch` samples: each layer's input and
// output, the backpropagated gradients, the input gradient and the accumulated parameter
// gradients. Sized at construction: passes allocate nothing.

#include <vector>

#include "rl/mlp.h"
#include "rl/tensor.h"

namespace nsr::rl {

// Scratch space for forward and backward passes of one network shape.
class MlpWorkspace {
 public:
  // Buffers for `network`'s shape and up to `max_batch` samples.
  MlpWorkspace(const Mlp& network, Eigen::Index max_batch);

  Eigen::Index max_batch() const { return max_batch_; }
  // The input of the next forward pass (input_size x n), written by the caller.
  MatrixRef input(Eigen::Index n);
  ConstMatrixRef input(Eigen::Index n) const;
  // The last forward pass's output (output_size x n).
  ConstMatrixRef output(Eigen::Index n) const;
  // Where the caller writes dL/doutput before a backward pass.
  MatrixRef output_gradient(Eigen::Index n);
  // The input gradient of the last backward pass (its requested rows, x n).
  ConstMatrixRef input_gradient(Eigen::Index n, int rows) const;
  // Accumulated parameter gradients, the network's block layout.
  Vector& gradients() { return gradients_; }
  const Vector& gradients() const { return gradients_; }
  // Sets the accumulated parameter gradients to zero.
  void zero_gradients() { gradients_.setZero(); }

 private:
  friend class Mlp;
  // Throws when n exceeds the batch the buffers were sized for.
  void check_batch(Eigen::Index n) const;

  Eigen::Index max_batch_;           // columns of every buffer
  std::vector<Matrix> activations_;  // [0] the input, [l + 1] layer l's output
  std::vector<Matrix> deltas_;       // [l] dL/d(output of layer l)
  Matrix input_gradient_;            // dL/dinput (rows as requested)
  Vector gradients_;                 // parameter gradients, accumulated
};

}  // namespace nsr::rl
