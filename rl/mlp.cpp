#include "rl/mlp.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "rl/mlp_workspace.h"

namespace nsr::rl {

// ---------------------------------------------------------------------------------------------
// Construction and parameters
// ---------------------------------------------------------------------------------------------

Mlp::Mlp(int input_size, const std::vector<int>& layer_sizes, Activation hidden,
         Activation output) {
  if (layer_sizes.empty()) throw std::invalid_argument("Mlp: at least one layer is needed");
  Eigen::Index offset = 0;
  int in = input_size;
  for (size_t l = 0; l < layer_sizes.size(); ++l) {
    const bool last = l + 1 == layer_sizes.size();
    layers_.emplace_back(in, layer_sizes[l], last ? output : hidden, offset);
    offset += layers_.back().parameter_count();
    in = layer_sizes[l];
  }
  parameters_ = Vector::Zero(offset);
}

int Mlp::max_width() const {
  int width = input_size();
  for (const DenseLayer& layer : layers_) width = std::max(width, layer.output_size());
  return width;
}

void Mlp::initialize(Random& random) {
  for (const DenseLayer& layer : layers_) layer.initialize(parameters_, random);
}

void Mlp::copy_parameters_from(const Mlp& other) {
  if (other.parameter_count() != parameter_count())
    throw std::invalid_argument("Mlp::copy_parameters_from: networks differ in shape");
  parameters_ = other.parameters_;
}

void Mlp::soft_update_from(const Mlp& online, float tau) {
  if (online.parameter_count() != parameter_count())
    throw std::invalid_argument("Mlp::soft_update_from: networks differ in shape");
  parameters_ = tau * online.parameters_ + (1.0f - tau) * parameters_;
}

// ---------------------------------------------------------------------------------------------
// Passes
// ---------------------------------------------------------------------------------------------

void Mlp::forward(MlpWorkspace& workspace, Eigen::Index n) const {
  workspace.check_batch(n);
  for (size_t l = 0; l < layers_.size(); ++l)
    layers_[l].forward(parameters_, workspace.activations_[l].leftCols(n),
                       workspace.activations_[l + 1].leftCols(n));
}

void Mlp::backward(MlpWorkspace& workspace, Eigen::Index n, Eigen::Index gradient_columns,
                   int input_gradient_first_row, int input_gradient_rows) const {
  workspace.check_batch(n);
  if (gradient_columns < 0 || gradient_columns > n)
    throw std::invalid_argument("Mlp::backward: gradient columns outside the batch");
  if (input_gradient_rows < 0 || input_gradient_first_row < 0 ||
      input_gradient_first_row + input_gradient_rows > input_size())
    throw std::invalid_argument("Mlp::backward: input-gradient rows outside the input");
  for (size_t l = layers_.size(); l-- > 0;) {
    auto X = workspace.activations_[l].leftCols(n);
    auto Y = workspace.activations_[l + 1].leftCols(n);
    auto dY = workspace.deltas_[l].leftCols(n);
    if (l > 0) {
      layers_[l].backward(parameters_, X, Y, dY, gradient_columns, workspace.gradients_,
                          workspace.deltas_[l - 1].leftCols(n));
    } else {
      layers_[l].backward(parameters_, X, Y, dY, gradient_columns, workspace.gradients_,
                          workspace.input_gradient_.topLeftCorner(input_gradient_rows, n),
                          input_gradient_first_row);
    }
  }
}

void Mlp::update(Adam& adam, const Vector& gradients) {
  if (gradients.size() != parameter_count())
    throw std::invalid_argument("Mlp::update: gradient block has the wrong size");
  adam.begin_step();
  for (const DenseLayer& layer : layers_) layer.update(adam, parameters_, gradients);
}

}  // namespace nsr::rl
