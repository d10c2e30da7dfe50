// Tests of rl/dense_layer: the forward pass against hand-computed values for each activation and
// the parameter layout inside the flat block; PyTorch's default initialisation bounds; and the
// backward pass (dW, db, dX) against central finite differences of a scalar loss evaluated in
// double precision by an independent forward pass written here, including the gradient_columns
// and input-row-subset options and the accumulation of parameter gradients.

#include "rl/dense_layer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include "rl/random.h"
#include "rl/tensor.h"
#include "tests/rl/gradient_check.h"

namespace nsr::rl {
namespace {

using test_support::activate;
using test_support::finite_differences;
using test_support::flat;
using test_support::random_matrix;
using test_support::relative_error;

using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---------------------------------------------------------------------------------------------
// Helpers: random data, an independent double-precision layer, finite differences
// ---------------------------------------------------------------------------------------------

// act(W X + b) in double for a layer whose parameters `p` are W (out x in, column-major) then b.
MatrixXd double_forward(int in, int out, Activation activation, const VectorXd& p,
                        const MatrixXd& x) {
  const Eigen::Map<const MatrixXd> w(p.data(), out, in);
  const Eigen::Map<const VectorXd> b(p.data() + Eigen::Index(out) * in, out);
  MatrixXd z = w * x;
  z.colwise() += b;
  return activate(activation, z);
}

constexpr Activation kActivations[] = {Activation::kIdentity, Activation::kRelu, Activation::kTanh};

// ---------------------------------------------------------------------------------------------
// Construction, layout and forward
// ---------------------------------------------------------------------------------------------

// Sizes and the parameter count (out x in weights plus out biases).
TEST(DenseLayerTest, SizesAndParameterCount) {
  const DenseLayer layer(5, 3, Activation::kRelu, 7);
  EXPECT_EQ(layer.input_size(), 5);
  EXPECT_EQ(layer.output_size(), 3);
  EXPECT_EQ(layer.activation(), Activation::kRelu);
  EXPECT_EQ(layer.offset(), 7);
  EXPECT_EQ(layer.parameter_count(), 18);
  EXPECT_EQ(DenseLayer::parameter_count(256, 4), 1028);
  EXPECT_THROW(DenseLayer(0, 3, Activation::kRelu, 0), std::invalid_argument);
  EXPECT_THROW(DenseLayer(3, -1, Activation::kRelu, 0), std::invalid_argument);
}

// A 3 -> 2 layer sitting at offset 3 of a 13-float block whose other entries are junk: W is read
// column-major from the offset, b right after it, and the forward pass equals the hand-computed
// Z = W X + b (exact in float) followed by each activation.
TEST(DenseLayerTest, ForwardMatchesHandComputationForEachActivation) {
  // W = [[1, -2, 0.5], [0.25, 1, -1]], b = [0.5, -1].
  Vector block = Vector::Constant(13, 100.0f);
  const float w_column_major[] = {1.0f, 0.25f, -2.0f, 1.0f, 0.5f, -1.0f};
  for (int i = 0; i < 6; ++i) block[3 + i] = w_column_major[i];
  block[9] = 0.5f;
  block[10] = -1.0f;
  // Columns x1 = (1, 2, 3), x2 = (-1, 0, 2), x3 = (2, 0.5, -1).
  Matrix x(3, 3);
  x << 1.0f, -1.0f, 2.0f,  //
      2.0f, 0.0f, 0.5f,    //
      3.0f, 2.0f, -1.0f;
  // z(x1) = (1 - 4 + 1.5 + 0.5, 0.25 + 2 - 3 - 1) = (-1, -1.75)
  // z(x2) = (-1 + 0 + 1 + 0.5, -0.25 + 0 - 2 - 1) = (0.5, -3.25)
  // z(x3) = (2 - 1 - 0.5 + 0.5, 0.5 + 0.5 + 1 - 1) = (1, 1)
  Matrix z(2, 3);
  z << -1.0f, 0.5f, 1.0f,  //
      -1.75f, -3.25f, 1.0f;

  for (Activation activation : kActivations) {
    SCOPED_TRACE(std::string(activation_name(activation)));
    const DenseLayer layer(3, 2, activation, 3);
    Matrix expected_weights(2, 3);
    expected_weights << 1.0f, -2.0f, 0.5f, 0.25f, 1.0f, -1.0f;
    EXPECT_EQ(Matrix(layer.weights(block)), expected_weights);
    EXPECT_EQ(Vector(layer.biases(block)), (Vector(2) << 0.5f, -1.0f).finished());

    Matrix y(2, 3);
    layer.forward(block, x, y);
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 2; ++i) {
        const double zij = z(i, j);
        const double expected = activation == Activation::kIdentity ? zij
                                : activation == Activation::kRelu   ? std::max(0.0, zij)
                                                                    : std::tanh(zij);
        EXPECT_NEAR(y(i, j), expected, 1e-6) << "row " << i << " column " << j;
      }
  }
}

// The forward pass writes into a block of a larger matrix (the workspaces pass leftCols views).
TEST(DenseLayerTest, ForwardIntoColumnBlock) {
  Random random(3);
  const DenseLayer layer(4, 3, Activation::kTanh, 0);
  Vector block(layer.parameter_count());
  layer.initialize(block, random);
  const Matrix x = random_matrix(4, 6, random);
  Matrix full(3, 6), wide = Matrix::Constant(3, 10, 42.0f);
  layer.forward(block, x, full);
  layer.forward(block, x, wide.leftCols(6));
  EXPECT_EQ(Matrix(wide.leftCols(6)), full);
  EXPECT_EQ(Matrix(wide.rightCols(4)), Matrix::Constant(3, 4, 42.0f));  // untouched
}

// Wrong shapes are rejected with std::invalid_argument.
TEST(DenseLayerTest, ShapeErrorsThrow) {
  const DenseLayer layer(3, 2, Activation::kRelu, 0);
  const Vector block = Vector::Zero(layer.parameter_count());
  Matrix x(3, 4), y(2, 4), dy(2, 4), dx(3, 4);
  Vector gradients = Vector::Zero(block.size());
  Matrix bad_x(4, 4), bad_y(3, 4), short_y(2, 3), bad_dx_cols(3, 3), too_tall_dx(4, 4);
  EXPECT_THROW(layer.forward(block, bad_x, y), std::invalid_argument);
  EXPECT_THROW(layer.forward(block, x, bad_y), std::invalid_argument);
  EXPECT_THROW(layer.forward(block, x, short_y), std::invalid_argument);
  EXPECT_THROW(layer.backward(block, bad_x, y, dy, 4, gradients, dx), std::invalid_argument);
  EXPECT_THROW(layer.backward(block, x, y, bad_y, 4, gradients, dx), std::invalid_argument);
  EXPECT_THROW(layer.backward(block, x, short_y, dy, 4, gradients, dx), std::invalid_argument);
  EXPECT_THROW(layer.backward(block, x, y, dy, 5, gradients, dx), std::invalid_argument);
  EXPECT_THROW(layer.backward(block, x, y, dy, 4, gradients, bad_dx_cols), std::invalid_argument);
  EXPECT_THROW(layer.backward(block, x, y, dy, 4, gradients, too_tall_dx), std::invalid_argument);
  // Rows [2, 4) of a 3-row input do not exist; nor do rows starting at -1.
  Matrix two_rows(2, 4);
  EXPECT_THROW(layer.backward(block, x, y, dy, 4, gradients, two_rows, 2), std::invalid_argument);
  EXPECT_THROW(layer.backward(block, x, y, dy, 4, gradients, two_rows, -1), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Initialisation
// ---------------------------------------------------------------------------------------------

// PyTorch's nn.Linear default: every weight and bias in [-1/sqrt(in), 1/sqrt(in)], roughly
// uniform (mean ~0, variance ~bound^2/3, each quarter of the range ~25 %), touching only the
// layer's own slice of the block, and reproducible from the seed.
TEST(DenseLayerTest, InitializationFollowsPyTorchDefaultBounds) {
  const int in = 64, out = 48;
  const DenseLayer layer(in, out, Activation::kRelu, 5);
  const Eigen::Index count = layer.parameter_count();
  Vector block = Vector::Constant(5 + count + 4, 7.0f);
  Random random(11);
  layer.initialize(block, random);
  const double bound = 1.0 / std::sqrt(double(in));
  const auto slice = block.segment(5, count);
  EXPECT_LE(slice.maxCoeff(), bound);
  EXPECT_GE(slice.minCoeff(), -bound);
  EXPECT_GT(slice.maxCoeff(), 0.98 * bound);
  EXPECT_LT(slice.minCoeff(), -0.98 * bound);
  const double mean = slice.cast<double>().mean();
  const double variance = (slice.cast<double>().array() - mean).square().mean();
  EXPECT_NEAR(mean, 0.0, 0.05 * bound);
  EXPECT_NEAR(variance, bound * bound / 3.0, 0.05 * bound * bound / 3.0);
  int quarters[4] = {0, 0, 0, 0};
  for (Eigen::Index i = 0; i < count; ++i)
    ++quarters[std::clamp(int((slice[i] + bound) / (0.5 * bound)), 0, 3)];
  for (int q : quarters) EXPECT_NEAR(double(q) / double(count), 0.25, 0.02);
  // The biases are drawn from the same range (not zero).
  EXPECT_GT(layer.biases(block).cwiseAbs().maxCoeff(), 0.5 * bound);
  // Outside the slice nothing changed.
  EXPECT_EQ(Vector(block.head(5)), Vector::Constant(5, 7.0f));
  EXPECT_EQ(Vector(block.tail(4)), Vector::Constant(4, 7.0f));
  // Same seed, same parameters.
  Vector again = Vector::Constant(block.size(), 7.0f);
  Random same(11);
  layer.initialize(again, same);
  EXPECT_EQ(again, block);
}

// ---------------------------------------------------------------------------------------------
// Backward
// ---------------------------------------------------------------------------------------------

// The layer's data for a gradient check: parameters at an offset inside a larger block, a batch,
// and the fixed random R of the loss L = sum(R ⊙ Y).
struct GradientProblem {
  static constexpr int kIn = 6, kOut = 5, kBatch = 7, kOffset = 4;
  explicit GradientProblem(Activation activation, std::uint64_t seed = 21)
      : layer(kIn, kOut, activation, kOffset) {
    Random random(seed);
    block = random_matrix(kOffset + layer.parameter_count() + 3, 1, random);
    // Larger-than-default parameters so that relu has both signs and tanh bends.
    block.segment(kOffset, layer.parameter_count()) *= 1.5f;
    x = random_matrix(kIn, kBatch, random, -2.0, 2.0);
    r = random_matrix(kOut, kBatch, random);
  }
  // The layer's parameters in double.
  VectorXd parameters() const {
    return block.segment(kOffset, layer.parameter_count()).cast<double>();
  }
  // L = sum over the first `columns` samples of R ⊙ act(W X + b), in double.
  double loss(const VectorXd& p, const MatrixXd& xd, Eigen::Index columns) const {
    const MatrixXd y = double_forward(kIn, kOut, layer.activation(), p, xd.leftCols(columns));
    return (r.cast<double>().leftCols(columns).array() * y.array()).sum();
  }

  DenseLayer layer;
  Vector block;  // the whole block, the layer's parameters at kOffset
  Matrix x, r;
};

// dW, db and dX of L = sum(R ⊙ Y) from DenseLayer::backward equal central finite differences of
// L computed in double from the same (float) parameters, for each activation.
TEST(DenseLayerTest, BackwardMatchesDoubleFiniteDifferences) {
  for (Activation activation : kActivations) {
    SCOPED_TRACE(std::string(activation_name(activation)));
    const GradientProblem problem(activation);
    const DenseLayer& layer = problem.layer;
    const int n = GradientProblem::kBatch;
    Matrix y(GradientProblem::kOut, n);
    layer.forward(problem.block, problem.x, y);
    Matrix dy = problem.r;
    Vector gradients = Vector::Zero(problem.block.size());
    Matrix dx(GradientProblem::kIn, n);
    layer.backward(problem.block, problem.x, y, dy, n, gradients, dx);

    const MatrixXd xd = problem.x.cast<double>();
    const VectorXd numeric_parameters = finite_differences(
        [&](const VectorXd& p) { return problem.loss(p, xd, n); }, problem.parameters());
    const VectorXd numeric_input = finite_differences(
        [&](const VectorXd& xf) {
          return problem.loss(problem.parameters(),
                              Eigen::Map<const MatrixXd>(xf.data(), xd.rows(), xd.cols()), n);
        },
        flat(problem.x));

    const VectorXd analytic_parameters =
        gradients.segment(GradientProblem::kOffset, layer.parameter_count()).cast<double>();
    const Eigen::Index weight_count = Eigen::Index(GradientProblem::kOut) * GradientProblem::kIn;
    const double error_w = relative_error(analytic_parameters.head(weight_count),
                                          numeric_parameters.head(weight_count));
    const double error_b = relative_error(analytic_parameters.tail(GradientProblem::kOut),
                                          numeric_parameters.tail(GradientProblem::kOut));
    const double error_x = relative_error(flat(dx), numeric_input);
    std::printf("[ measured ] %s: max relative error dW %.2e, db %.2e, dX %.2e\n",
                std::string(activation_name(activation)).c_str(), error_w, error_b, error_x);
    EXPECT_LT(error_w, 1e-4);
    EXPECT_LT(error_b, 1e-4);
    EXPECT_LT(error_x, 1e-4);
    // Nothing outside the layer's slice of the gradient block was written.
    EXPECT_EQ(Vector(gradients.head(GradientProblem::kOffset)),
              Vector::Zero(GradientProblem::kOffset));
    EXPECT_EQ(Vector(gradients.tail(3)), Vector::Zero(3));
    // backward turned dY into dL/dZ in place: for identity dZ = R.
    if (activation == Activation::kIdentity) {
      EXPECT_EQ(dy, problem.r);
    }
  }
}

// With gradient_columns = k only the first k samples contribute to dW and db (the gradient of the
// loss restricted to those columns), while dX still covers every column; with 0 the parameter
// gradients are left untouched.
TEST(DenseLayerTest, GradientColumnsLimitParameterGradients) {
  const int k = 3;
  for (Activation activation : kActivations) {
    SCOPED_TRACE(std::string(activation_name(activation)));
    const GradientProblem problem(activation, 33);
    const DenseLayer& layer = problem.layer;
    const int n = GradientProblem::kBatch;
    Matrix y(GradientProblem::kOut, n);
    layer.forward(problem.block, problem.x, y);

    Matrix dy = problem.r;
    Vector gradients = Vector::Zero(problem.block.size());
    Matrix dx(GradientProblem::kIn, n);
    layer.backward(problem.block, problem.x, y, dy, k, gradients, dx);
    const MatrixXd xd = problem.x.cast<double>();
    const VectorXd numeric = finite_differences(
        [&](const VectorXd& p) { return problem.loss(p, xd, k); }, problem.parameters());
    const double error = relative_error(
        gradients.segment(GradientProblem::kOffset, layer.parameter_count()).cast<double>(),
        numeric);
    std::printf("[ measured ] %s, first %d of %d columns: max relative error dW,db %.2e\n",
                std::string(activation_name(activation)).c_str(), k, n, error);
    EXPECT_LT(error, 1e-4);

    // dX is the same as with all columns contributing to the parameters.
    Matrix dy_all = problem.r;
    Vector gradients_all = Vector::Zero(problem.block.size());
    Matrix dx_all(GradientProblem::kIn, n);
    layer.backward(problem.block, problem.x, y, dy_all, n, gradients_all, dx_all);
    EXPECT_EQ(dx, dx_all);

    // gradient_columns = 0: parameter gradients untouched (here: stay at their junk values).
    Matrix dy_none = problem.r;
    Vector untouched = Vector::Constant(problem.block.size(), 3.0f);
    Matrix dx_none(GradientProblem::kIn, n);
    layer.backward(problem.block, problem.x, y, dy_none, 0, untouched, dx_none);
    EXPECT_EQ(untouched, Vector::Constant(problem.block.size(), 3.0f));
    EXPECT_EQ(dx_none, dx_all);
  }
}

// dX restricted to input rows [first, first + rows) equals those rows of the full dX, and a dX
// with no rows skips the input gradient (parameter gradients still computed).
TEST(DenseLayerTest, InputGradientRowSubset) {
  const GradientProblem problem(Activation::kTanh, 44);
  const DenseLayer& layer = problem.layer;
  const int n = GradientProblem::kBatch;
  Matrix y(GradientProblem::kOut, n);
  layer.forward(problem.block, problem.x, y);
  Matrix dy = problem.r;
  Vector gradients = Vector::Zero(problem.block.size());
  Matrix dx_full(GradientProblem::kIn, n);
  layer.backward(problem.block, problem.x, y, dy, n, gradients, dx_full);

  for (int first = 0; first < GradientProblem::kIn; ++first)
    for (int rows = 1; first + rows <= GradientProblem::kIn; ++rows) {
      Matrix dy_copy = problem.r;
      Vector g = Vector::Zero(problem.block.size());
      // Written into a block of a larger matrix, as the workspaces do.
      Matrix buffer = Matrix::Constant(GradientProblem::kIn, n + 2, -9.0f);
      layer.backward(problem.block, problem.x, y, dy_copy, n, g, buffer.topLeftCorner(rows, n),
                     first);
      EXPECT_TRUE(buffer.topLeftCorner(rows, n).isApprox(dx_full.middleRows(first, rows), 1e-6f))
          << "rows [" << first << ", " << first + rows << ")";
      EXPECT_EQ(g, gradients);
    }

  Matrix dy_copy = problem.r;
  Vector g = Vector::Zero(problem.block.size());
  Matrix no_rows(0, n);
  layer.backward(problem.block, problem.x, y, dy_copy, n, g, no_rows);
  EXPECT_EQ(g, gradients);
}

// Parameter gradients accumulate (+=): on top of existing values, and two backward calls give
// twice one call's gradient.
TEST(DenseLayerTest, ParameterGradientsAccumulate) {
  for (Activation activation : kActivations) {
    SCOPED_TRACE(std::string(activation_name(activation)));
    const GradientProblem problem(activation, 55);
    const DenseLayer& layer = problem.layer;
    const int n = GradientProblem::kBatch;
    Matrix y(GradientProblem::kOut, n);
    layer.forward(problem.block, problem.x, y);
    Matrix dx(GradientProblem::kIn, n);

    Matrix dy = problem.r;
    Vector once = Vector::Zero(problem.block.size());
    layer.backward(problem.block, problem.x, y, dy, n, once, dx);

    Vector twice = Vector::Zero(problem.block.size());
    for (int call = 0; call < 2; ++call) {
      Matrix dy_call = problem.r;  // dY is consumed by each call
      layer.backward(problem.block, problem.x, y, dy_call, n, twice, dx);
    }
    EXPECT_TRUE(twice.isApprox(2.0f * once, 1e-6f));

    Random random(5);
    const Vector initial = random_matrix(problem.block.size(), 1, random);
    Vector on_top = initial;
    Matrix dy_top = problem.r;
    layer.backward(problem.block, problem.x, y, dy_top, n, on_top, dx);
    EXPECT_TRUE(on_top.isApprox(initial + once, 1e-6f));
  }
}

// One optimiser step through the layer updates exactly its slice of the block (as Adam::step on
// that slice alone would) and leaves the rest of the block alone.
TEST(DenseLayerTest, UpdateStepsOnlyTheLayerSlice) {
  Random random(8);
  const DenseLayer layer(3, 2, Activation::kRelu, 2);
  Vector block = random_matrix(2 + layer.parameter_count() + 2, 1, random);
  const Vector gradients = random_matrix(block.size(), 1, random);
  Vector expected_slice = block.segment(2, layer.parameter_count());
  Adam reference(layer.parameter_count(), AdamSettings{});
  reference.step(expected_slice, gradients.segment(2, layer.parameter_count()));

  Vector updated = block;
  Adam adam(block.size(), AdamSettings{});
  adam.begin_step();
  layer.update(adam, updated, gradients);
  EXPECT_EQ(Vector(updated.segment(2, layer.parameter_count())), expected_slice);
  EXPECT_EQ(Vector(updated.head(2)), Vector(block.head(2)));
  EXPECT_EQ(Vector(updated.tail(2)), Vector(block.tail(2)));
}

}  // namespace
}  // namespace nsr::rl
