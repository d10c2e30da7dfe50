// Tests of rl/random_network_distillation: the shapes and parameter counts of the NSR reference's
// rnd.py, the initialisation order, the novelty (a SUM over the 128 outputs of squared differences)
// against the two networks run separately and against an independent double forward, the gradient
// of the RND loss mean_i n_i w.r.t. the predictor against double finite differences, training on a
// fixed batch, the frozen target, the errors and the checkpoint round trip.

#include "rl/random_network_distillation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "rl/mlp.h"
#include "rl/mlp_workspace.h"
#include "rl/random.h"
#include "rl/tensor.h"
#include "tests/rl/gradient_check.h"

namespace nsr::rl {
namespace {

using test_support::random_matrix;
using test_support::relative_error;

using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// A relu MLP with an identity output in double: input -> sizes..., each layer W (out x in,
// column-major) then b in `p`.
MatrixXd double_forward(int input, const std::vector<int>& sizes, const VectorXd& p,
                        const MatrixXd& x) {
  MatrixXd a = x;
  Eigen::Index offset = 0;
  int in = input;
  for (size_t l = 0; l < sizes.size(); ++l) {
    const int out = sizes[l];
    const Eigen::Map<const MatrixXd> w(p.data() + offset, out, in);
    const Eigen::Map<const VectorXd> b(p.data() + offset + Eigen::Index(out) * in, out);
    MatrixXd z = w * a;
    z.colwise() += b;
    a = l + 1 == sizes.size() ? z : MatrixXd(z.cwiseMax(0.0));
    offset += Eigen::Index(out) * in + out;
    in = out;
  }
  return a;
}

// The novelties n_i = sum_k (T(x_i)_k - P(x_i)_k)² in double.
VectorXd double_novelty(int input, int hidden, const VectorXd& target, const VectorXd& predictor,
                        const MatrixXd& x) {
  const MatrixXd t = double_forward(input, {hidden, hidden}, target, x);
  const MatrixXd p = double_forward(input, {hidden, hidden, hidden}, predictor, x);
  return (t - p).colwise().squaredNorm().transpose();
}

// Central difference of `loss` in parameter i of `p`, step 1e-6 relative, in double.
double central_difference(const std::function<double(const VectorXd&)>& loss, VectorXd& p,
                          Eigen::Index i) {
  const double p0 = p[i];
  const double h = 1e-6 * std::max(1.0, std::abs(p0));
  p[i] = p0 + h;
  const double plus = loss(p);
  const double up = p[i];
  p[i] = p0 - h;
  const double minus = loss(p);
  const double down = p[i];
  p[i] = p0;
  return (plus - minus) / (up - down);
}

// The gradient of the last train() recovered from the predictor's Adam after its first step:
// m = (1 - beta1) g.
VectorXd first_step_gradient(const RandomNetworkDistillation& rnd) {
  EXPECT_EQ(rnd.optimizer().step_count(), 1);
  return rnd.optimizer().first_moment().cast<double>() /
         (1.0 - double(rnd.optimizer().settings().beta1));
}

// ---------------------------------------------------------------------------------------------
// Shapes and initialisation
// ---------------------------------------------------------------------------------------------

// The NSR reference's rnd.py: target o -> 128 -> ReLU -> 128, predictor
// o -> 128 -> ReLU -> 128 -> ReLU -> 128, identity outputs, and the parameter counts for the real
// observation sizes (25: Push, PickAndPlace, Slide; 10: Reach). The predictor's Adam has lr 1e-4.
TEST(RandomNetworkDistillationTest, ShapesAndParameterCounts) {
  Random random(1);
  const RandomNetworkDistillation rnd25(25, 4, random);
  EXPECT_EQ(rnd25.target().parameter_count(), 19840);
  EXPECT_EQ(rnd25.predictor().parameter_count(), 36352);
  const RandomNetworkDistillation rnd10(10, 4, random);
  EXPECT_EQ(rnd10.target().parameter_count(), 17920);
  EXPECT_EQ(rnd10.predictor().parameter_count(), 34432);

  ASSERT_EQ(rnd25.target().layers().size(), 2u);
  ASSERT_EQ(rnd25.predictor().layers().size(), 3u);
  for (const Mlp* network : {&rnd25.target(), &rnd25.predictor()}) {
    EXPECT_EQ(network->input_size(), 25);
    EXPECT_EQ(network->output_size(), 128);
    for (size_t l = 0; l < network->layers().size(); ++l) {
      EXPECT_EQ(network->layers()[l].output_size(), 128);
      EXPECT_EQ(network->layers()[l].activation(),
                l + 1 == network->layers().size() ? Activation::kIdentity : Activation::kRelu);
    }
  }
  EXPECT_FLOAT_EQ(rnd25.optimizer().settings().learning_rate, 1e-4f);
  EXPECT_EQ(rnd25.optimizer().step_count(), 0);
}

// Both networks take PyTorch's default initialisation from the given stream, target first.
TEST(RandomNetworkDistillationTest, InitialisesTargetThenPredictor) {
  Random random(42);
  const RandomNetworkDistillation rnd(10, 4, random);
  Random same(42);
  Mlp target(10, {128, 128}, Activation::kRelu, Activation::kIdentity);
  Mlp predictor(10, {128, 128, 128}, Activation::kRelu, Activation::kIdentity);
  target.initialize(same);
  predictor.initialize(same);
  EXPECT_EQ(rnd.target().parameters(), target.parameters());
  EXPECT_EQ(rnd.predictor().parameters(), predictor.parameters());
  // The stream continues after both networks.
  EXPECT_EQ(random.next_u64(), same.next_u64());
}

// ---------------------------------------------------------------------------------------------
// Novelty
// ---------------------------------------------------------------------------------------------

// n_i is the SUM over the 128 outputs of (target - predictor)²: compared with the two networks
// run separately through their own workspaces (float, tight) and with the double forward pass.
TEST(RandomNetworkDistillationTest, NoveltyIsSumOfSquaredDifferences) {
  Random random(5);
  RandomNetworkDistillation rnd(25, 16, random);
  const Matrix x = random_matrix(25, 9, random, -5.0, 5.0);
  Vector novelty(9);
  rnd.compute_novelty(x, novelty);

  MlpWorkspace target_workspace(rnd.target(), 9), predictor_workspace(rnd.predictor(), 9);
  target_workspace.input(9) = x;
  predictor_workspace.input(9) = x;
  rnd.target().forward(target_workspace, 9);
  rnd.predictor().forward(predictor_workspace, 9);
  const Matrix difference = target_workspace.output(9) - predictor_workspace.output(9);
  ASSERT_EQ(difference.rows(), 128);
  for (int i = 0; i < 9; ++i) {
    double sum = 0.0;
    for (int k = 0; k < 128; ++k) sum += double(difference(k, i)) * difference(k, i);
    EXPECT_NEAR(novelty[i], sum, 1e-6 * sum) << "sample " << i;
    // Not the mean over the outputs.
    EXPECT_GT(novelty[i], 10.0 * sum / 128.0);
  }
  const VectorXd expected =
      double_novelty(25, 128, rnd.target().parameters().cast<double>(),
                     rnd.predictor().parameters().cast<double>(), x.cast<double>());
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(novelty[i], expected[i], 1e-5 * expected[i]);

  // A batch of fewer columns gives the same novelties for those columns.
  Vector first(3);
  rnd.compute_novelty(x.leftCols(3), first);
  EXPECT_TRUE(first.isApprox(novelty.head(3), 1e-6f));
}

// The gradient of the RND loss mean_i n_i w.r.t. every predictor parameter (small RND, 16 wide)
// equals double finite differences of the double forward; train() returns that loss.
TEST(RandomNetworkDistillationTest, PredictorGradientMatchesDoubleFiniteDifferences) {
  const int input = 6, hidden = 16, n = 5;
  Random random(7);
  RandomNetworkDistillation rnd(input, 8, random, RndSettings{.hidden_size = hidden});
  const Matrix x = random_matrix(input, n, random, -3.0, 3.0);
  const VectorXd target = rnd.target().parameters().cast<double>();
  VectorXd predictor = rnd.predictor().parameters().cast<double>();
  const MatrixXd xd = x.cast<double>();
  auto loss = [&](const VectorXd& p) {
    return double_novelty(input, hidden, target, p, xd).mean();
  };

  Vector novelty(n);
  rnd.compute_novelty(x, novelty);
  const float reported = rnd.train();
  const double expected_loss = loss(predictor);
  EXPECT_NEAR(reported, expected_loss, 1e-5 * expected_loss);
  EXPECT_NEAR(reported, novelty.cast<double>().mean(), 1e-6 * expected_loss);

  VectorXd numeric(predictor.size());
  for (Eigen::Index i = 0; i < predictor.size(); ++i)
    numeric[i] = central_difference(loss, predictor, i);
  const double error = relative_error(first_step_gradient(rnd), numeric);
  std::printf("[ measured ] RND %d-%d predictor (%lld params): max relative gradient error %.2e\n",
              input, hidden, static_cast<long long>(predictor.size()), error);
  EXPECT_LT(error, 1e-4);
}

// The same check at the real width (128) on 400 parameters spread over the block (every layer,
// weights and biases), for an input of 10.
TEST(RandomNetworkDistillationTest, PredictorGradientAtFullWidthOnSampledParameters) {
  const int input = 10, n = 8;
  Random random(9);
  RandomNetworkDistillation rnd(input, n, random);
  const Matrix x = random_matrix(input, n, random, -3.0, 3.0);
  const VectorXd target = rnd.target().parameters().cast<double>();
  VectorXd predictor = rnd.predictor().parameters().cast<double>();
  const MatrixXd xd = x.cast<double>();
  auto loss = [&](const VectorXd& p) { return double_novelty(input, 128, target, p, xd).mean(); };

  Vector novelty(n);
  rnd.compute_novelty(x, novelty);
  rnd.train();
  const VectorXd analytic = first_step_gradient(rnd);

  // 100 indices in each layer's weights and 33 in each layer's biases.
  std::vector<Eigen::Index> indices;
  for (const DenseLayer& layer : rnd.predictor().layers()) {
    const Eigen::Index weights = Eigen::Index(layer.output_size()) * layer.input_size();
    for (int k = 0; k < 100; ++k)
      indices.push_back(layer.offset() + random.uniform_int(int(weights)));
    for (int k = 0; k < 33; ++k)
      indices.push_back(layer.offset() + weights + random.uniform_int(layer.output_size()));
  }
  VectorXd numeric(indices.size()), sampled(indices.size());
  for (size_t k = 0; k < indices.size(); ++k) {
    numeric[k] = central_difference(loss, predictor, indices[k]);
    sampled[k] = analytic[indices[k]];
  }
  const double error = relative_error(sampled, numeric);
  std::printf("[ measured ] RND 10-128 predictor, %zu sampled params: max relative error %.2e\n",
              indices.size(), error);
  EXPECT_LT(error, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Training
// ---------------------------------------------------------------------------------------------

// 50 steps on a fixed batch lower the loss steadily, while the target network stays bit-for-bit
// the same and the optimiser counts the steps.
TEST(RandomNetworkDistillationTest, TrainingReducesLossAndTargetStaysFrozen) {
  Random random(13);
  RandomNetworkDistillation rnd(10, 64, random);
  const Vector target_before = rnd.target().parameters();
  const Vector predictor_before = rnd.predictor().parameters();
  const Matrix x = random_matrix(10, 64, random, -2.0, 2.0);
  Vector novelty(64);
  std::vector<float> losses;
  for (int step = 0; step < 50; ++step) {
    rnd.compute_novelty(x, novelty);
    losses.push_back(rnd.train());
  }
  rnd.compute_novelty(x, novelty);
  const float final_loss = novelty.mean();
  std::printf("[ measured ] RND loss on a fixed batch: %.4f -> %.4f after 50 steps\n", losses[0],
              final_loss);
  EXPECT_LT(final_loss, 0.8f * losses[0]);
  for (size_t s = 1; s < losses.size(); ++s) EXPECT_LT(losses[s], losses[s - 1]) << "step " << s;
  EXPECT_EQ(rnd.target().parameters(), target_before);
  EXPECT_NE(rnd.predictor().parameters(), predictor_before);
  EXPECT_EQ(rnd.optimizer().step_count(), 50);
}

// train() needs a compute_novelty() first; the novelty vector must match the batch; batches larger
// than max_batch are refused.
TEST(RandomNetworkDistillationTest, Errors) {
  Random random(2);
  RandomNetworkDistillation rnd(4, 3, random, RndSettings{.hidden_size = 8});
  EXPECT_THROW(rnd.train(), std::logic_error);
  const Matrix x = Matrix::Ones(4, 3);
  Vector wrong(2);
  EXPECT_THROW(rnd.compute_novelty(x, wrong), std::invalid_argument);
  const Matrix too_many = Matrix::Ones(4, 4);
  Vector four(4);
  EXPECT_THROW(rnd.compute_novelty(too_many, four), std::invalid_argument);
}

// save/load carries both networks and the optimiser: a loaded RND (built from another seed) gives
// the same novelties and the same next training step; another input size is std::runtime_error.
TEST(RandomNetworkDistillationTest, SaveLoadRoundTrip) {
  Random random(3);
  RandomNetworkDistillation rnd(6, 5, random, RndSettings{.hidden_size = 16});
  const Matrix x = random_matrix(6, 5, random);
  Vector novelty(5);
  rnd.compute_novelty(x, novelty);
  rnd.train();
  std::stringstream stream;
  rnd.save(stream);
  const std::string saved = stream.str();

  Random other(99);
  RandomNetworkDistillation loaded(6, 5, other, RndSettings{.hidden_size = 16});
  std::istringstream in(saved);
  loaded.load(in);
  EXPECT_EQ(loaded.target().parameters(), rnd.target().parameters());
  EXPECT_EQ(loaded.predictor().parameters(), rnd.predictor().parameters());
  EXPECT_EQ(loaded.optimizer().step_count(), 1);
  Vector a(5), b(5);
  rnd.compute_novelty(x, a);
  loaded.compute_novelty(x, b);
  EXPECT_EQ(a, b);
  rnd.train();
  loaded.train();
  EXPECT_EQ(loaded.predictor().parameters(), rnd.predictor().parameters());

  RandomNetworkDistillation wrong(7, 5, other, RndSettings{.hidden_size = 16});
  std::istringstream in_wrong(saved);
  EXPECT_THROW(wrong.load(in_wrong), std::runtime_error);
}

}  // namespace
}  // namespace nsr::rl
