#include "rl/mlp_workspace.h"

#include <stdexcept>
#include <string>

namespace nsr::rl {

MlpWorkspace::MlpWorkspace(const Mlp& network, Eigen::Index max_batch) : max_batch_(max_batch) {
  if (max_batch <= 0) throw std::invalid_argument("MlpWorkspace: max_batch must be positive");
  activations_.emplace_back(Matrix::Zero(network.input_size(), max_batch));
  for (const DenseLayer& layer : network.layers()) {
    activations_.emplace_back(Matrix::Zero(layer.output_size(), max_batch));
    deltas_.emplace_back(Matrix::Zero(layer.output_size(), max_batch));
  }
  input_gradient_ = Matrix::Zero(network.input_size(), max_batch);
  gradients_ = Vector::Zero(network.parameter_count());
}

void MlpWorkspace::check_batch(Eigen::Index n) const {
  if (n < 0 || n > max_batch_)
    throw std::invalid_argument("MlpWorkspace: batch of " + std::to_string(n) +
                                " samples, buffers hold " + std::to_string(max_batch_));
}

MatrixRef MlpWorkspace::input(Eigen::Index n) {
  check_batch(n);
  return activations_.front().leftCols(n);
}

ConstMatrixRef MlpWorkspace::input(Eigen::Index n) const {
  check_batch(n);
  return activations_.front().leftCols(n);
}

ConstMatrixRef MlpWorkspace::output(Eigen::Index n) const {
  check_batch(n);
  return activations_.back().leftCols(n);
}

MatrixRef MlpWorkspace::output_gradient(Eigen::Index n) {
  check_batch(n);
  return deltas_.back().leftCols(n);
}

ConstMatrixRef MlpWorkspace::input_gradient(Eigen::Index n, int rows) const {
  check_batch(n);
  return input_gradient_.topLeftCorner(rows, n);
}

}  // namespace nsr::rl
