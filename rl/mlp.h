#pragma once
// A multilayer perceptron of dense layers whose parameters form one flat float32 block. The
// network holds parameters only; the activations of a forward pass, the backpropagated
// gradients and the accumulated parameter gradients live in an `MlpWorkspace`, so several
// threads can run passes of one network at once, each in its own workspace.

#include <vector>

#include "rl/activation.h"
#include "rl/adam.h"
#include "rl/dense_layer.h"
#include "rl/random.h"
#include "rl/tensor.h"

namespace nsr::rl {

class MlpWorkspace;

// The network: layer sizes fixed at construction, parameters in one block.
class Mlp {
 public:
  // input -> layer_sizes[0] -> ... -> layer_sizes.back(); `hidden` after every layer but the
  // last, `output` after the last. Parameters start at zero: call `initialize`.
  Mlp(int input_size, const std::vector<int>& layer_sizes, Activation hidden, Activation output);

  // ------------------------------------------------------------------ shape
  int input_size() const { return layers_.front().input_size(); }
  int output_size() const { return layers_.back().output_size(); }
  Eigen::Index parameter_count() const { return parameters_.size(); }
  const std::vector<DenseLayer>& layers() const { return layers_; }
  // The widest layer output (workspace buffers are this tall).
  int max_width() const;

  // ------------------------------------------------------------------ parameters
  // PyTorch's default initialisation, layer by layer in order.
  void initialize(Random& random);
  Vector& parameters() { return parameters_; }
  const Vector& parameters() const { return parameters_; }
  // Hard copy of another network of the same shape (target networks at the start).
  void copy_parameters_from(const Mlp& other);
  // Soft update: this <- tau * online + (1 - tau) * this (polyak 1 - tau).
  void soft_update_from(const Mlp& online, float tau);

  // ------------------------------------------------------------------ passes
  // Forward pass of the first n columns of `workspace.input(n)` (written by the caller); the
  // result is `workspace.output(n)` and the activations stay for a backward pass.
  void forward(MlpWorkspace& workspace, Eigen::Index n) const;
  // Backward pass of the last forward pass from dL/doutput, which the caller has written into
  // `workspace.output_gradient(n)` (it is consumed). Parameter gradients of the first
  // `gradient_columns` samples are added to `workspace.gradients()` (0: none; the other
  // columns only pass gradients to the input). If `input_gradient_rows` > 0, dL/dinput rows
  // [input_gradient_first_row, + input_gradient_rows) go to `workspace.input_gradient(n)`.
  void backward(MlpWorkspace& workspace, Eigen::Index n, Eigen::Index gradient_columns,
                int input_gradient_first_row = 0, int input_gradient_rows = 0) const;
  // One Adam step on every layer from a gradient block of this network's layout.
  void update(Adam& adam, const Vector& gradients);

 private:
  std::vector<DenseLayer> layers_;  // in order, input to output
  Vector parameters_;               // every layer's W then b, back to back
};

}  // namespace nsr::rl
