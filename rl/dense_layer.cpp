#include "rl/dense_layer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace nsr::rl {

namespace {

// Throws when a batch matrix has the wrong number of rows.
void check_rows(const char* what, Eigen::Index rows, int expected) {
  if (rows != expected)
    throw std::invalid_argument(std::string("DenseLayer: ") + what + " has " +
                                std::to_string(rows) + " rows, expected " +
                                std::to_string(expected));
}

}  // namespace

DenseLayer::DenseLayer(int input_size, int output_size, Activation activation, Eigen::Index offset)
    : input_size_(input_size), output_size_(output_size), activation_(activation), offset_(offset) {
  if (input_size <= 0 || output_size <= 0)
    throw std::invalid_argument("DenseLayer: sizes must be positive, got " +
                                std::to_string(input_size) + " -> " + std::to_string(output_size));
}

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

void DenseLayer::initialize(VectorRef block, Random& random) const {
  const double bound = 1.0 / std::sqrt(double(input_size_));
  for (Eigen::Index i = 0; i < parameter_count(); ++i)
    block[offset_ + i] = float(random.uniform(-bound, bound));
}

Eigen::Map<const Matrix> DenseLayer::weights(const Vector& block) const {
  return Eigen::Map<const Matrix>(block.data() + offset_, output_size_, input_size_);
}

Eigen::Map<const Vector> DenseLayer::biases(const Vector& block) const {
  return Eigen::Map<const Vector>(block.data() + offset_ + Eigen::Index(output_size_) * input_size_,
                                  output_size_);
}

// ---------------------------------------------------------------------------------------------
// Forward, backward, update
// ---------------------------------------------------------------------------------------------

void DenseLayer::forward(const Vector& block, ConstMatrixRef X, MatrixRef Y) const {
  check_rows("forward input", X.rows(), input_size_);
  check_rows("forward output", Y.rows(), output_size_);
  if (Y.cols() != X.cols()) throw std::invalid_argument("DenseLayer: forward batch sizes differ");
  Y.noalias() = weights(block) * X;
  Y.colwise() += biases(block);
  switch (activation_) {
    case Activation::kIdentity:
      break;
    case Activation::kRelu:
      Y = Y.cwiseMax(0.0f);
      break;
    case Activation::kTanh:
      Y = Y.array().tanh();
      break;
  }
}

void DenseLayer::backward(const Vector& block, ConstMatrixRef X, ConstMatrixRef Y, MatrixRef dY,
                          Eigen::Index gradient_columns, Vector& gradient_block, MatrixRef dX,
                          int dX_first_row) const {
  check_rows("backward input", X.rows(), input_size_);
  check_rows("backward output gradient", dY.rows(), output_size_);
  if (Y.cols() != X.cols() || dY.cols() != X.cols() || gradient_columns > X.cols())
    throw std::invalid_argument("DenseLayer: backward batch sizes differ");
  // dL/dZ from dL/dY through the activation, written over dY.
  switch (activation_) {
    case Activation::kIdentity:
      break;
    case Activation::kRelu:
      dY = (Y.array() > 0.0f).select(dY, 0.0f);
      break;
    case Activation::kTanh:
      dY.array() *= 1.0f - Y.array().square();
      break;
  }
  if (gradient_columns > 0) {
    Eigen::Map<Matrix> dW(gradient_block.data() + offset_, output_size_, input_size_);
    Eigen::Map<Vector> db(
        gradient_block.data() + offset_ + Eigen::Index(output_size_) * input_size_, output_size_);
    dW.noalias() += dY.leftCols(gradient_columns) * X.leftCols(gradient_columns).transpose();
    db.noalias() += dY.leftCols(gradient_columns).rowwise().sum();
  }
  if (dX.rows() > 0) {
    if (dX_first_row < 0 || dX_first_row + dX.rows() > input_size_ || dX.cols() != dY.cols())
      throw std::invalid_argument("DenseLayer: input-gradient rows or columns out of range");
    dX.noalias() = weights(block).middleCols(dX_first_row, dX.rows()).transpose() * dY;
  }
}

void DenseLayer::update(Adam& adam, Vector& block, const Vector& gradient_block) const {
  adam.update_slice(offset_, block.segment(offset_, parameter_count()),
                    gradient_block.segment(offset_, parameter_count()));
}

}  // namespace nsr::rl
