// Tests of rl/mlp and rl/mlp_workspace: the network's shape and flat parameter layout, the
// forward pass and the backward pass (parameter and input gradients) of whole networks through a
// workspace against an independent double-precision forward pass and its central finite
// differences, the gradient_columns / input-row options, accumulation, the hard and soft copies
// of target networks, the Adam update and the workspace's batch-size checks.

#include "rl/mlp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <vector>

#include "rl/adam.h"
#include "rl/mlp_workspace.h"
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
// Helpers: random data, an independent double-precision network, finite differences
// ---------------------------------------------------------------------------------------------

// The network in double, from its own description (not the Mlp's layers): input -> sizes[0] ->
// ... with every layer's W (out x in, column-major) then b back to back in the parameters.
struct DoubleMlp {
  int input;
  std::vector<int> sizes;
  Activation hidden, output;

  Eigen::Index parameter_count() const {
    Eigen::Index count = 0;
    int in = input;
    for (int out : sizes) {
      count += Eigen::Index(out) * in + out;
      in = out;
    }
    return count;
  }
  MatrixXd forward(const VectorXd& p, const MatrixXd& x) const {
    MatrixXd a = x;
    Eigen::Index offset = 0;
    int in = input;
    for (size_t l = 0; l < sizes.size(); ++l) {
      const int out = sizes[l];
      const Eigen::Map<const MatrixXd> w(p.data() + offset, out, in);
      const Eigen::Map<const VectorXd> b(p.data() + offset + Eigen::Index(out) * in, out);
      MatrixXd z = w * a;
      z.colwise() += b;
      a = activate(l + 1 == sizes.size() ? output : hidden, z);
      offset += Eigen::Index(out) * in + out;
      in = out;
    }
    return a;
  }
};

// Whether `actual` is one of the float roundings of tau * online + (1 - tau) * target that a
// compiler may produce (separately rounded products, or either product fused into the sum).
bool is_soft_update(float actual, float online, float target, float tau) {
  volatile float a = tau * online;
  volatile float b = (1.0f - tau) * target;
  const float unfused = a + b;
  return actual == unfused || actual == std::fma(tau, online, b) ||
         actual == std::fma(1.0f - tau, target, a);
}

// The network of most tests: 5 -> 7 -> 6 -> 3, relu hidden, tanh output.
Mlp make_network(std::uint64_t seed, Activation output = Activation::kTanh, int outputs = 3) {
  Mlp network(5, {7, 6, outputs}, Activation::kRelu, output);
  Random random(seed);
  network.initialize(random);
  // Larger-than-default parameters, so that relu units have both signs and tanh bends.
  network.parameters() *= 2.0f;
  return network;
}

// ---------------------------------------------------------------------------------------------
// Shape and parameters
// ---------------------------------------------------------------------------------------------

// Layers, offsets (W then b of each layer back to back), sizes and activations.
TEST(MlpTest, ShapeAndLayout) {
  const Mlp network(5, {7, 6, 3}, Activation::kRelu, Activation::kTanh);
  EXPECT_EQ(network.input_size(), 5);
  EXPECT_EQ(network.output_size(), 3);
  EXPECT_EQ(network.max_width(), 7);
  EXPECT_EQ(network.parameter_count(), (5 * 7 + 7) + (7 * 6 + 6) + (6 * 3 + 3));
  ASSERT_EQ(network.layers().size(), 3u);
  EXPECT_EQ(network.layers()[0].offset(), 0);
  EXPECT_EQ(network.layers()[1].offset(), 42);
  EXPECT_EQ(network.layers()[2].offset(), 90);
  EXPECT_EQ(network.layers()[0].activation(), Activation::kRelu);
  EXPECT_EQ(network.layers()[1].activation(), Activation::kRelu);
  EXPECT_EQ(network.layers()[2].activation(), Activation::kTanh);
  EXPECT_EQ(network.layers()[1].input_size(), 7);
  // Parameters start at zero.
  EXPECT_EQ(network.parameters(), Vector::Zero(network.parameter_count()));
  // The input may be the widest.
  EXPECT_EQ(Mlp(9, {4, 2}, Activation::kRelu, Activation::kIdentity).max_width(), 9);
  EXPECT_THROW(Mlp(5, {}, Activation::kRelu, Activation::kTanh), std::invalid_argument);
}

// initialize(): every layer uniform within its own ±1/sqrt(fan_in), reproducible from the seed.
TEST(MlpTest, InitializationUsesEachLayersFanIn) {
  Mlp network(5, {40, 30, 3}, Activation::kRelu, Activation::kTanh);
  Random random(4);
  network.initialize(random);
  for (const DenseLayer& layer : network.layers()) {
    const double bound = 1.0 / std::sqrt(double(layer.input_size()));
    const auto slice = network.parameters().segment(layer.offset(), layer.parameter_count());
    EXPECT_LE(slice.cwiseAbs().maxCoeff(), bound);
    EXPECT_GT(slice.cwiseAbs().maxCoeff(), 0.9 * bound);
  }
  Mlp again(5, {40, 30, 3}, Activation::kRelu, Activation::kTanh);
  Random same(4);
  again.initialize(same);
  EXPECT_EQ(again.parameters(), network.parameters());
}

// Hard copy: equal parameters; shapes must agree.
TEST(MlpTest, CopyParametersFrom) {
  const Mlp online = make_network(1);
  Mlp target = make_network(2);
  ASSERT_NE(target.parameters(), online.parameters());
  target.copy_parameters_from(online);
  EXPECT_EQ(target.parameters(), online.parameters());
  Mlp other(5, {7, 6, 2}, Activation::kRelu, Activation::kTanh);
  EXPECT_THROW(other.copy_parameters_from(online), std::invalid_argument);
}

// Soft update: target = tau * online + (1 - tau) * target element by element in float, and
// tau = 1 / tau = 0 give the online / unchanged target; shapes must agree.
TEST(MlpTest, SoftUpdateFrom) {
  const Mlp online = make_network(1);
  Mlp target = make_network(2);
  const Vector before = target.parameters();
  const float tau = 0.05f;
  target.soft_update_from(online, tau);
  for (Eigen::Index i = 0; i < before.size(); ++i)
    ASSERT_TRUE(is_soft_update(target.parameters()[i], online.parameters()[i], before[i], tau))
        << "parameter " << i << ": " << target.parameters()[i];
  Mlp copy = make_network(2);
  copy.soft_update_from(online, 1.0f);
  EXPECT_EQ(copy.parameters(), online.parameters());
  Mlp same = make_network(2);
  same.soft_update_from(online, 0.0f);
  EXPECT_EQ(same.parameters(), before);
  Mlp other(5, {7, 6, 2}, Activation::kRelu, Activation::kTanh);
  EXPECT_THROW(other.soft_update_from(online, tau), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Passes
// ---------------------------------------------------------------------------------------------

// The forward pass of n <= max_batch columns equals the double forward pass.
TEST(MlpTest, ForwardMatchesDoubleForward) {
  const Mlp network = make_network(7);
  const DoubleMlp reference{5, {7, 6, 3}, Activation::kRelu, Activation::kTanh};
  ASSERT_EQ(reference.parameter_count(), network.parameter_count());
  Random random(8);
  const Matrix x = random_matrix(5, 6, random, -2.0, 2.0);
  MlpWorkspace workspace(network, 8);
  workspace.input(6) = x;
  network.forward(workspace, 6);
  const MatrixXd expected =
      reference.forward(network.parameters().cast<double>(), x.cast<double>());
  const Matrix output = workspace.output(6);
  EXPECT_LT((output.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5);
  // A smaller batch in the same workspace gives the same leading columns.
  workspace.input(2) = x.leftCols(2);
  network.forward(workspace, 2);
  EXPECT_TRUE(Matrix(workspace.output(2)).isApprox(output.leftCols(2), 1e-6f));
}

// The data of a whole-network gradient check: L = sum over the first `columns` samples of
// R ⊙ output, R fixed and random.
struct NetworkProblem {
  NetworkProblem(Activation output, int outputs, std::uint64_t seed)
      : network(make_network(seed, output, outputs)),
        reference{5, {7, 6, outputs}, Activation::kRelu, output} {
    Random random(seed + 100);
    x = random_matrix(5, kBatch, random, -2.0, 2.0);
    r = random_matrix(outputs, kBatch, random);
  }
  double loss(const VectorXd& p, const MatrixXd& xd, Eigen::Index columns) const {
    const MatrixXd y = reference.forward(p, xd.leftCols(columns));
    return (r.cast<double>().leftCols(columns).array() * y.array()).sum();
  }
  static constexpr int kBatch = 6;
  Mlp network;
  DoubleMlp reference;
  Matrix x, r;
};

// Parameter and input gradients of a whole network through a workspace (larger than the batch)
// equal double finite differences, for a tanh-output (actor-like) and an identity-output
// (critic-like) network.
TEST(MlpTest, BackwardMatchesDoubleFiniteDifferences) {
  struct Case {
    Activation output;
    int outputs;
  };
  for (const Case c : {Case{Activation::kTanh, 3}, Case{Activation::kIdentity, 1}}) {
    SCOPED_TRACE(std::string(activation_name(c.output)));
    const NetworkProblem problem(c.output, c.outputs, 17);
    const int n = NetworkProblem::kBatch;
    MlpWorkspace workspace(problem.network, 8);
    workspace.input(n) = problem.x;
    problem.network.forward(workspace, n);
    workspace.output_gradient(n) = problem.r;
    workspace.zero_gradients();
    problem.network.backward(workspace, n, n, 0, 5);

    const MatrixXd xd = problem.x.cast<double>();
    const VectorXd p = problem.network.parameters().cast<double>();
    const VectorXd numeric_parameters =
        finite_differences([&](const VectorXd& q) { return problem.loss(q, xd, n); }, p);
    const VectorXd numeric_input = finite_differences(
        [&](const VectorXd& xf) {
          return problem.loss(p, Eigen::Map<const MatrixXd>(xf.data(), 5, n), n);
        },
        flat(problem.x));
    const double error_parameters =
        relative_error(workspace.gradients().cast<double>(), numeric_parameters);
    const double error_input = relative_error(flat(workspace.input_gradient(n, 5)), numeric_input);
    std::printf("[ measured ] 5-7-6-%d relu/%s: max relative error parameters %.2e, input %.2e\n",
                c.outputs, std::string(activation_name(c.output)).c_str(), error_parameters,
                error_input);
    EXPECT_LT(error_parameters, 1e-4);
    EXPECT_LT(error_input, 1e-4);
  }
}

// gradient_columns = k: parameter gradients of the loss over the first k samples only; the input
// gradient rows [1, 4) still cover every column (and equal those rows of the finite differences).
TEST(MlpTest, BackwardGradientColumnsAndInputRows) {
  const NetworkProblem problem(Activation::kTanh, 3, 29);
  const int n = NetworkProblem::kBatch, k = 4;
  MlpWorkspace workspace(problem.network, n);
  workspace.input(n) = problem.x;
  problem.network.forward(workspace, n);
  workspace.output_gradient(n) = problem.r;
  workspace.zero_gradients();
  problem.network.backward(workspace, n, k, 1, 3);

  const MatrixXd xd = problem.x.cast<double>();
  const VectorXd p = problem.network.parameters().cast<double>();
  const VectorXd numeric_parameters =
      finite_differences([&](const VectorXd& q) { return problem.loss(q, xd, k); }, p);
  const VectorXd numeric_input = finite_differences(
      [&](const VectorXd& xf) {
        return problem.loss(p, Eigen::Map<const MatrixXd>(xf.data(), 5, n), n);
      },
      flat(problem.x));
  const Eigen::Map<const MatrixXd> numeric_input_matrix(numeric_input.data(), 5, n);
  const double error_parameters =
      relative_error(workspace.gradients().cast<double>(), numeric_parameters);
  const MatrixXd rows = numeric_input_matrix.middleRows(1, 3);
  const double error_rows = relative_error(flat(workspace.input_gradient(n, 3)),
                                           Eigen::Map<const VectorXd>(rows.data(), rows.size()));
  std::printf("[ measured ] first %d of %d columns: parameters %.2e; input rows [1, 4): %.2e\n", k,
              n, error_parameters, error_rows);
  EXPECT_LT(error_parameters, 1e-4);
  EXPECT_LT(error_rows, 1e-4);

  // gradient_columns = 0: no parameter gradients at all.
  workspace.input(n) = problem.x;
  problem.network.forward(workspace, n);
  workspace.output_gradient(n) = problem.r;
  workspace.zero_gradients();
  problem.network.backward(workspace, n, 0, 0, 5);
  EXPECT_EQ(workspace.gradients(), Vector::Zero(problem.network.parameter_count()));
}

// Parameter gradients accumulate across backward passes until zero_gradients().
TEST(MlpTest, GradientsAccumulateUntilZeroed) {
  const NetworkProblem problem(Activation::kTanh, 3, 31);
  const int n = NetworkProblem::kBatch;
  MlpWorkspace workspace(problem.network, n);
  auto pass = [&] {
    workspace.input(n) = problem.x;
    problem.network.forward(workspace, n);
    workspace.output_gradient(n) = problem.r;
    problem.network.backward(workspace, n, n);
  };
  workspace.zero_gradients();
  pass();
  const Vector once = workspace.gradients();
  ASSERT_GT(once.cwiseAbs().maxCoeff(), 0.0f);
  pass();
  EXPECT_TRUE(workspace.gradients().isApprox(2.0f * once, 1e-6f));
  workspace.zero_gradients();
  pass();
  EXPECT_EQ(workspace.gradients(), once);
}

// Mlp::update is one Adam step over the whole block (each layer's slice in turn, one step count).
TEST(MlpTest, UpdateIsOneAdamStepOnTheBlock) {
  Mlp network = make_network(3);
  Random random(9);
  const Vector gradients = random_matrix(network.parameter_count(), 1, random);
  Vector expected = network.parameters();
  Adam reference(network.parameter_count(), AdamSettings{});
  reference.step(expected, gradients);
  Adam adam(network.parameter_count(), AdamSettings{});
  network.update(adam, gradients);
  // Equal up to float rounding: a slice's SIMD body and scalar tail depend on where the slice
  // starts, and the compiler may fuse the multiply-adds differently in each (measured: a few
  // 1e-9). The step itself is ~lr = 1e-3, so 1e-8 is 1e-5 of a step.
  const Vector difference = network.parameters() - expected;
  std::printf("[ measured ] layer-wise vs whole-block Adam step: max |difference| %.3g\n",
              double(difference.cwiseAbs().maxCoeff()));
  EXPECT_LT(difference.cwiseAbs().maxCoeff(), 1e-8f);
  EXPECT_EQ(adam.step_count(), 1);
  EXPECT_THROW(network.update(adam, Vector::Zero(network.parameter_count() - 1)),
               std::invalid_argument);
}

// Batches larger than the workspace, negative batches and an empty workspace are refused.
TEST(MlpTest, WorkspaceBatchSizeChecksThrow) {
  const Mlp network = make_network(5);
  EXPECT_THROW(MlpWorkspace(network, 0), std::invalid_argument);
  MlpWorkspace workspace(network, 4);
  EXPECT_EQ(workspace.max_batch(), 4);
  EXPECT_EQ(workspace.gradients().size(), network.parameter_count());
  EXPECT_THROW(workspace.input(5), std::invalid_argument);
  EXPECT_THROW(workspace.input(-1), std::invalid_argument);
  EXPECT_THROW(static_cast<const MlpWorkspace&>(workspace).output(5), std::invalid_argument);
  EXPECT_THROW(workspace.output_gradient(5), std::invalid_argument);
  EXPECT_THROW(static_cast<const MlpWorkspace&>(workspace).input_gradient(5, 5),
               std::invalid_argument);
  EXPECT_THROW(network.forward(workspace, 5), std::invalid_argument);
  EXPECT_THROW(network.backward(workspace, 5, 5), std::invalid_argument);
  // gradient_columns outside [0, n].
  workspace.input(4).setZero();
  network.forward(workspace, 4);
  workspace.output_gradient(4).setOnes();
  EXPECT_THROW(network.backward(workspace, 4, 5), std::invalid_argument);
  EXPECT_THROW(network.backward(workspace, 4, -1), std::invalid_argument);
  // Input-gradient rows beyond the input.
  workspace.output_gradient(4).setOnes();
  EXPECT_THROW(network.backward(workspace, 4, 4, 3, 3), std::invalid_argument);
}

}  // namespace
}  // namespace nsr::rl
