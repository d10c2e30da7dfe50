#pragma once
// What the gradient checks of tests/rl/ share: random float batches, activations in double,
// central finite differences in double, and the relative error of a float gradient against a
// double reference.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>

#include "rl/activation.h"
#include "rl/random.h"
#include "rl/tensor.h"

namespace nsr::rl::test_support {

// A matrix of uniform draws in [low, high).
inline Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, Random& random, double low = -1.0,
                            double high = 1.0) {
  Matrix m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = float(random.uniform(low, high));
  return m;
}

// act(Z) in double.
inline Eigen::MatrixXd activate(Activation activation, const Eigen::MatrixXd& z) {
  switch (activation) {
    case Activation::kIdentity:
      return z;
    case Activation::kRelu:
      return z.cwiseMax(0.0);
    case Activation::kTanh:
      return z.array().tanh().matrix();
  }
  return z;
}

// Central differences of `loss` at `x`, step 1e-6 relative (at least 1e-6), all in double.
inline Eigen::VectorXd finite_differences(const std::function<double(const Eigen::VectorXd&)>& loss,
                                          Eigen::VectorXd x) {
  Eigen::VectorXd gradient(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double x0 = x[i];
    const double h = 1e-6 * std::max(1.0, std::abs(x0));
    x[i] = x0 + h;
    const double plus = loss(x);
    const double up = x[i];
    x[i] = x0 - h;
    const double minus = loss(x);
    const double down = x[i];
    x[i] = x0;
    gradient[i] = (plus - minus) / (up - down);
  }
  return gradient;
}

// The largest element-wise relative error of a float gradient against a double reference; each
// element's error is relative to max(|reference|, 1e-3 * max |reference|), so that elements near
// zero (whose float value is pure round-off of larger terms) are judged on the gradient's scale.
inline double relative_error(const Eigen::VectorXd& analytic, const Eigen::VectorXd& reference) {
  EXPECT_EQ(analytic.size(), reference.size());
  const double scale = std::max(reference.cwiseAbs().maxCoeff(), 1e-12);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < reference.size(); ++i)
    worst = std::max(worst, std::abs(analytic[i] - reference[i]) /
                                std::max(std::abs(reference[i]), 1e-3 * scale));
  return worst;
}

// A flattened copy of a float matrix, in double.
inline Eigen::VectorXd flat(const Matrix& m) {
  return Eigen::Map<const Vector>(m.data(), m.size()).cast<double>();
}

}  // namespace nsr::rl::test_support
