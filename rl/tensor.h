#pragma once
// The learner's numeric types: float32 Eigen matrices with one column per sample (a batch of n
// samples of width d is a d x n matrix, so each sample is contiguous), and views into them.

#include <Eigen/Core>
#include <cstdint>

namespace nsr::rl {

// A batch: rows are features, columns are samples (column-major).
using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
// One sample, a bias, or a flat block of parameters.
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;
// Views of a batch that may be a block of a larger one (e.g. its first n columns).
using MatrixRef = Eigen::Ref<Matrix>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;
// Views of a vector or flat parameter block.
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = Eigen::Ref<const Vector>;
// A weight matrix living inside a flat parameter block.
using MatrixMap = Eigen::Map<Matrix>;
using VectorMap = Eigen::Map<Vector>;

}  // namespace nsr::rl
