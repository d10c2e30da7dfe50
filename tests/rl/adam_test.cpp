// Tests of rl/adam: three steps on a few scalar parameters against PyTorch's torch.optim.Adam
// sequence computed here in double, the size of the first step (lr·sign(g)), updates of one
// slice of a block, the precondition errors, and the checkpoint round trip.

#include "rl/adam.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>

#include "rl/tensor.h"

namespace nsr::rl {
namespace {

// PyTorch's Adam (no weight decay, no amsgrad) on scalars, in double:
//   m = b1 m + (1 - b1) g, v = b2 v + (1 - b2) g²,
//   p -= (lr / (1 - b1^t)) · m / (sqrt(v) / sqrt(1 - b2^t) + eps).
struct DoubleAdam {
  double lr, b1 = 0.9, b2 = 0.999, eps = 1e-8;
  std::array<double, 5> m{}, v{};
  int t = 0;
  void step(std::array<double, 5>& p, const std::array<double, 5>& g) {
    ++t;
    for (size_t i = 0; i < p.size(); ++i) {
      m[i] = b1 * m[i] + (1.0 - b1) * g[i];
      v[i] = b2 * v[i] + (1.0 - b2) * g[i] * g[i];
      const double step_size = lr / (1.0 - std::pow(b1, t));
      const double denominator = std::sqrt(v[i]) / std::sqrt(1.0 - std::pow(b2, t)) + eps;
      p[i] -= step_size * m[i] / denominator;
    }
  }
};

// The defaults are PyTorch's (betas 0.9 / 0.999, eps 1e-8) with lr 1e-3.
TEST(AdamTest, DefaultSettings) {
  const AdamSettings settings;
  EXPECT_FLOAT_EQ(settings.learning_rate, 1e-3f);
  EXPECT_EQ(settings.beta1, 0.9);
  EXPECT_EQ(settings.beta2, 0.999);
  EXPECT_FLOAT_EQ(settings.epsilon, 1e-8f);
  const Adam adam(4, settings);
  EXPECT_EQ(adam.step_count(), 0);
  EXPECT_EQ(adam.first_moment(), Vector::Zero(4));
  EXPECT_EQ(adam.second_moment(), Vector::Zero(4));
}

// Steps 1, 2 and 3 with fixed gradients match the double PyTorch sequence: the parameters to
// ~1e-6 relative, and the displacement from the start (the part Adam computes) to ~1e-5
// relative. Parameter 3 gets g = 0 at step 3 yet keeps moving (momentum); parameter 4 never has
// a gradient and never moves.
TEST(AdamTest, MatchesPyTorchSequence) {
  const std::array<double, 5> start = {0.5, -1.25, 2.0, 0.0, 0.75};
  const std::array<std::array<double, 5>, 3> gradients = {{
      {0.1, -2.0, 1e-3, 0.5, 0.0},
      {-0.3, -1.0, 2e-3, 0.5, 0.0},
      {0.2, 0.5, -1e-3, 0.0, 0.0},
  }};
  const float lr = 0.01f;
  DoubleAdam reference{.lr = double(lr)};
  std::array<double, 5> expected = start;

  Adam adam(5, AdamSettings{.learning_rate = lr});
  Vector p(5);
  for (int i = 0; i < 5; ++i) p[i] = float(start[i]);
  float parameter3_after_step2 = 0.0f;
  double worst_displacement = 0.0;  // relative error of p_t - p_0
  for (int t = 0; t < 3; ++t) {
    if (t == 2) parameter3_after_step2 = p[3];
    Vector g(5);
    for (int i = 0; i < 5; ++i) g[i] = float(gradients[t][i]);
    adam.step(p, g);
    reference.step(expected, gradients[t]);
    EXPECT_EQ(adam.step_count(), t + 1);
    for (int i = 0; i < 5; ++i) {
      SCOPED_TRACE("step " + std::to_string(t + 1) + ", parameter " + std::to_string(i));
      EXPECT_NEAR(p[i], expected[i], 1e-6 * std::max(std::abs(expected[i]), double(lr)));
      const double moved = double(p[i]) - start[i], expected_moved = expected[i] - start[i];
      EXPECT_NEAR(moved, expected_moved, 1e-5 * std::abs(expected_moved) + 1e-7);
      if (expected_moved != 0.0)
        worst_displacement = std::max(worst_displacement,
                                      std::abs(moved - expected_moved) / std::abs(expected_moved));
      EXPECT_NEAR(adam.first_moment()[i], reference.m[i], 1e-6 * std::abs(reference.m[i]) + 1e-12);
      EXPECT_NEAR(adam.second_moment()[i], reference.v[i], 1e-6 * std::abs(reference.v[i]) + 1e-15);
    }
  }
  std::printf("[ measured ] Adam vs PyTorch sequence: max relative error of p_t - p_0 %.2e\n",
              worst_displacement);
  EXPECT_EQ(p[4], 0.75f);
  EXPECT_LT(p[3], parameter3_after_step2);  // g = 0 at step 3, but m > 0 moves it down
}

// PyTorch's stored second moment after one step is float(1 - beta2) · g² with 1 - beta2 taken in
// double (addcmul_(g, g, value=1 - beta2)), i.e. 0.001f · g², not (1.0f - 0.999f) · g² =
// 0.00099998713 · g²: the betas are held in double for that.
TEST(AdamTest, SecondMomentMatchesPyTorchAfterOneStep) {
  Adam adam(1, AdamSettings{});
  Vector p = Vector::Constant(1, 1.0f), g = Vector::Constant(1, 2.0f);
  adam.step(p, g);
  const double pytorch_v = double(float(1.0 - 0.999)) * 4.0;
  EXPECT_NEAR(adam.second_moment()[0], pytorch_v, 1e-6 * pytorch_v);
}

// The first step moves every parameter by lr·g/(|g| + eps) ≈ lr·sign(g), whatever |g|.
TEST(AdamTest, FirstStepMovesByLearningRateTimesSign) {
  const float lr = 1e-3f;
  Adam adam(6, AdamSettings{.learning_rate = lr});
  Vector p = Vector::Constant(6, 1.0f);
  Vector g(6);
  g << 1e-3f, -1e-3f, 0.5f, -7.0f, 300.0f, -0.02f;
  adam.step(p, g);
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(double(p[i]) - 1.0, -double(lr) * (g[i] > 0 ? 1.0 : -1.0), 1e-3 * lr)
        << "gradient " << g[i];
}

// update_slice(offset, ...) updates exactly the given parameters with the moments at
// [offset, offset + n) of the block: the same values as an Adam of that slice alone, the other
// moments left at zero. Several slices of one step share the step count.
TEST(AdamTest, UpdateSliceUpdatesOneSlice) {
  Vector block(7);
  block << 0.1f, 0.2f, 0.3f, -0.4f, 0.5f, 0.6f, 0.7f;
  Vector gradients(7);
  gradients << 1.0f, -2.0f, 0.25f, 4.0f, -0.5f, 3.0f, 1.5f;

  Vector slice_alone = block.segment(2, 3);
  Adam alone(3, AdamSettings{});
  alone.step(slice_alone, gradients.segment(2, 3));
  alone.step(slice_alone, gradients.segment(2, 3));

  Adam adam(7, AdamSettings{});
  Vector updated = block;
  for (int step = 0; step < 2; ++step) {
    adam.begin_step();
    adam.update_slice(2, updated.segment(2, 3), gradients.segment(2, 3));
  }
  EXPECT_EQ(Vector(updated.segment(2, 3)), slice_alone);
  EXPECT_EQ(Vector(updated.head(2)), Vector(block.head(2)));
  EXPECT_EQ(Vector(updated.tail(2)), Vector(block.tail(2)));
  EXPECT_EQ(Vector(adam.first_moment().segment(2, 3)), alone.first_moment());
  EXPECT_EQ(Vector(adam.first_moment().head(2)), Vector::Zero(2));
  EXPECT_EQ(Vector(adam.second_moment().tail(2)), Vector::Zero(2));

  // Two slices in one step equal one whole-block step.
  Adam whole(7, AdamSettings{});
  Vector by_step = block;
  whole.step(by_step, gradients);
  Adam split(7, AdamSettings{});
  Vector by_slices = block;
  split.begin_step();
  split.update_slice(0, by_slices.head(4), gradients.head(4));
  split.update_slice(4, by_slices.tail(3), gradients.tail(3));
  EXPECT_EQ(by_slices, by_step);
  EXPECT_EQ(split.step_count(), 1);
}

// A slice outside the block or of mismatched sizes is std::invalid_argument; an update before
// begin_step is std::logic_error.
TEST(AdamTest, UpdateSliceErrors) {
  Adam adam(5, AdamSettings{});
  Vector p = Vector::Zero(3), g = Vector::Ones(3), g2 = Vector::Ones(2);
  EXPECT_THROW(adam.update_slice(0, p, g), std::logic_error);
  adam.begin_step();
  EXPECT_THROW(adam.update_slice(3, p, g), std::invalid_argument);
  EXPECT_THROW(adam.update_slice(-1, p, g), std::invalid_argument);
  EXPECT_THROW(adam.update_slice(0, p, g2), std::invalid_argument);
  EXPECT_NO_THROW(adam.update_slice(2, p, g));
}

// save/load restores the step count and both moments, so a loaded optimiser continues exactly as
// the saved one; a state of another size, or a truncated one, is std::runtime_error.
TEST(AdamTest, SaveLoadRoundTrip) {
  Adam adam(4, AdamSettings{.learning_rate = 0.01f});
  Vector p(4), g(4);
  p << 1.0f, -2.0f, 3.0f, 0.5f;
  g << 0.3f, -0.1f, 2.0f, -5.0f;
  adam.step(p, g);
  adam.step(p, 0.5f * g);
  std::stringstream stream;
  adam.save(stream);
  const std::string saved = stream.str();

  Adam loaded(4, AdamSettings{.learning_rate = 0.01f});
  std::istringstream in(saved);
  loaded.load(in);
  EXPECT_EQ(loaded.step_count(), 2);
  EXPECT_EQ(loaded.first_moment(), adam.first_moment());
  EXPECT_EQ(loaded.second_moment(), adam.second_moment());
  Vector p_saved = p, p_loaded = p;
  adam.step(p_saved, g);
  loaded.step(p_loaded, g);
  EXPECT_EQ(p_loaded, p_saved);

  Adam wrong_size(5, AdamSettings{});
  std::istringstream in_wrong(saved);
  EXPECT_THROW(wrong_size.load(in_wrong), std::runtime_error);
  Adam truncated(4, AdamSettings{});
  std::istringstream in_short(saved.substr(0, saved.size() - 3));
  EXPECT_THROW(truncated.load(in_short), std::runtime_error);
  std::istringstream in_empty("");
  EXPECT_THROW(truncated.load(in_empty), std::runtime_error);
}

}  // namespace
}  // namespace nsr::rl
