#pragma once
// A float32 dense layer y = act(W x + b) over a batch (one column per sample), with explicit
// forward, backward and update. Its parameters live in a flat block owned by the network
// (W column-major, then b), so that the optimiser, the target networks' soft update, the
// gradient reduction across workers and checkpoints all work on one contiguous vector.

#include "rl/activation.h"
#include "rl/adam.h"
#include "rl/random.h"
#include "rl/tensor.h"

namespace nsr::rl {

// One dense layer: sizes, activation and where its parameters sit in the network's block.
class DenseLayer {
 public:
  // A layer from `input_size` to `output_size` whose W starts at `offset` in the block.
  DenseLayer(int input_size, int output_size, Activation activation, Eigen::Index offset);

  // Parameters of a layer of these sizes: output x input weights plus output biases.
  static Eigen::Index parameter_count(int input_size, int output_size) {
    return Eigen::Index(output_size) * input_size + output_size;
  }

  // ------------------------------------------------------------------ sizes
  int input_size() const { return input_size_; }
  int output_size() const { return output_size_; }
  Activation activation() const { return activation_; }
  Eigen::Index offset() const { return offset_; }  // of W in the block; b follows it
  Eigen::Index parameter_count() const { return parameter_count(input_size_, output_size_); }

  // ------------------------------------------------------------------ parameters
  // PyTorch's nn.Linear default: W and b uniform in [-1/sqrt(input_size), 1/sqrt(input_size)].
  void initialize(VectorRef block, Random& random) const;
  // Views of W and b inside a parameter (or gradient) block.
  Eigen::Map<const Matrix> weights(const Vector& block) const;
  Eigen::Map<const Vector> biases(const Vector& block) const;

  // ------------------------------------------------------------------ forward, backward, update
  // Y = act(W X + b) for the X.cols() samples of X (input_size rows); Y is output_size x n.
  void forward(const Vector& block, ConstMatrixRef X, MatrixRef Y) const;
  // Backpropagates dL/dY (in `dY`, output_size x n) given the forward pass's X and Y:
  //  - turns dY into dL/dZ in place (Z = W X + b, the pre-activation);
  //  - if `gradient_columns` > 0, adds the parameter gradients of the first `gradient_columns`
  //    samples to `gradient_block` (dW += dZ Xᵀ, db += row sums of dZ);
  //  - if `dX` has rows, writes dL/dX = Wᵀ dZ for input rows [dX_first_row, + dX.rows()).
  void backward(const Vector& block, ConstMatrixRef X, ConstMatrixRef Y, MatrixRef dY,
                Eigen::Index gradient_columns, Vector& gradient_block, MatrixRef dX,
                int dX_first_row = 0) const;
  // One optimiser step on this layer's slice of the block (Adam::begin_step comes first).
  void update(Adam& adam, Vector& block, const Vector& gradient_block) const;

 private:
  int input_size_;         // columns of W
  int output_size_;        // rows of W
  Activation activation_;  // applied to W x + b
  Eigen::Index offset_;    // of W in the flat block
};

}  // namespace nsr::rl
