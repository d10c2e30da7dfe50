// Tests of rl/sample_weighting: every weighting mode on small novelty vectors whose batch
// statistics are worked out by hand in the comments (m = mean, s = unbiased std, ε = 1e-6), the
// s = 0 case, the draws of the random modes, determinism, and the errors.

#include "rl/sample_weighting.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

namespace nsr::rl {
namespace {

using ::testing::HasSubstr;

// A float vector from a list.
Vector vec(std::initializer_list<float> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (float x : values) v[i++] = x;
  return v;
}

// Element-wise closeness of a weight view to the expected values.
void expect_near(ConstVectorRef actual, const Vector& expected, double tolerance,
                 const char* what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(actual.size(), expected.size());
  for (Eigen::Index i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(actual[i], expected[i], tolerance) << "sample " << i;
  }
}

// Exact equality of two weight views.
void expect_equal(ConstVectorRef a, ConstVectorRef b, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.size(), b.size());
  for (Eigen::Index i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "sample " << i;
}

// The weights of one compute() in `mode` with the default parameters.
SampleWeighting computed(WeightingMode mode, const Vector& novelty, std::uint64_t seed = 1,
                         WeightingParameters parameters = {}) {
  SampleWeighting weighting(mode, parameters, 16);
  Random rng(seed);
  weighting.compute(novelty, rng);
  return weighting;
}

// Batch A = {1, 2, 3, 4, 10}: m = 20/5 = 4, deviations −3, −2, −1, 0, 6, Σd² = 50,
// s² = 50/4 = 12.5, s = 3.5355339 (> 1, so the nsr formula squashes the weights toward 1).
const Vector kBatchA = vec({1, 2, 3, 4, 10});

// Batch B = {0.25, 0.75, 0.75, 1, 1.25, 2}: m = 6/6 = 1, deviations −0.75, −0.25, −0.25, 0,
// 0.25, 1, Σd² = 0.5625 + 3·0.0625 + 1 = 1.75, s² = 1.75/5 = 0.35, s = 0.5916080,
// s·(s + ε) = 0.3500005916; z / s = d / 0.3500005916 = −2.1428535, −0.7142845, −0.7142845, 0,
// 0.7142845, 2.8571380.
const Vector kBatchB = vec({0.25f, 0.75f, 0.75f, 1, 1.25f, 2});

// Batch C = {0, 0.25, 0.5, 0.75, 1}: m = 0.5, deviations ±0.5, ±0.25, 0, Σd² = 0.625,
// s² = 0.15625, s = 0.3952847, s·(s + ε) = 0.1562504; z / s = −3.1999919, −1.5999960, 0,
// 1.5999960, 3.1999919.
const Vector kBatchC = vec({0, 0.25f, 0.5f, 0.75f, 1});

// Batch D = nine 0s and one 10: m = 1, deviations −1 (×9) and 9, Σd² = 9 + 81 = 90,
// s² = 90/9 = 10, s = 3.1622777.
const Vector kBatchD = vec({0, 0, 0, 0, 0, 0, 0, 0, 0, 10});

// ---------------------------------------------------------------------------------------------
// Mode names
// ---------------------------------------------------------------------------------------------

TEST(WeightingModeTest, NamesRoundTrip) {
  EXPECT_EQ(parse_weighting_mode("none"), WeightingMode::kNone);
  EXPECT_EQ(parse_weighting_mode("nsr"), WeightingMode::kNsr);
  EXPECT_EQ(parse_weighting_mode("nsr_zscore"), WeightingMode::kNsrZscore);
  EXPECT_EQ(parse_weighting_mode("mean"), WeightingMode::kMean);
  EXPECT_EQ(parse_weighting_mode("random"), WeightingMode::kRandom);
  EXPECT_EQ(parse_weighting_mode("random_scalar"), WeightingMode::kRandomScalar);
  EXPECT_EQ(parse_weighting_mode("counts"), WeightingMode::kCounts);
  for (WeightingMode mode : kWeightingModes) {
    EXPECT_EQ(parse_weighting_mode(weighting_mode_name(mode)), mode);
  }
}

TEST(WeightingModeTest, UnknownNameListsTheValidOnes) {
  for (const char* name : {"rnd_norm", "NSR", "", "counts "}) {
    try {
      parse_weighting_mode(name);
      ADD_FAILURE() << "no error for '" << name << "'";
    } catch (const std::invalid_argument& error) {
      const std::string message = error.what();
      EXPECT_THAT(message, HasSubstr("'" + std::string(name) + "'"));
      for (WeightingMode mode : kWeightingModes) {
        EXPECT_THAT(message, HasSubstr(std::string(weighting_mode_name(mode))));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Deterministic modes
// ---------------------------------------------------------------------------------------------

TEST(SampleWeightingTest, NoneIsAllOnes) {
  const SampleWeighting w = computed(WeightingMode::kNone, kBatchA);
  EXPECT_EQ(w.passes(), 1);
  expect_near(w.critic_weights(), Vector::Ones(5), 0.0, "critic");
  expect_near(w.actor_weights(), Vector::Ones(5), 0.0, "actor");
  expect_near(w.action_penalty_weights(), Vector::Ones(5), 0.0, "penalty");
  expect_near(w.reference_weights(), Vector::Ones(5), 0.0, "reference");
  EXPECT_EQ(w.mean(), 1.0f);
  EXPECT_EQ(w.max(), 1.0f);
  // The statistics are still computed (for logging).
  EXPECT_DOUBLE_EQ(w.novelty_mean(), 4.0);
  EXPECT_NEAR(w.novelty_std(), std::sqrt(12.5), 1e-12);
}

TEST(SampleWeightingTest, NsrAsCodedSquashesWhenStdAboveOne) {
  // A: w = clamp(d / (s·(s + ε)) + 1, 1, 3); s·(s + ε) = 12.5 + 3.5e-6. Samples at or below the
  // mean get 1; the 10 gets 1 + 6 / 12.5000035 = 1.4799999.
  const SampleWeighting w = computed(WeightingMode::kNsr, kBatchA);
  const Vector expected = vec({1, 1, 1, 1, 1.4799999f});
  expect_near(w.critic_weights(), expected, 1e-6, "critic");
  expect_equal(w.actor_weights(), w.critic_weights(), "actor = critic");
  expect_equal(w.reference_weights(), w.critic_weights(), "reference = critic");
  expect_near(w.action_penalty_weights(), Vector::Ones(5), 0.0, "penalty unweighted");
  EXPECT_NEAR(w.mean(), (4 + 1.4799999) / 5, 1e-6);
  EXPECT_NEAR(w.max(), 1.4799999, 1e-6);
}

TEST(SampleWeightingTest, NsrAsCodedSaturatesAtMax) {
  // B: 1 + z / s = −1.14, 0.29, 0.29, 1, 1.7142845, 3.857 → clamped to 1, 1, 1, 1, 1.7142845, 3:
  // below the mean → 1, at the mean → exactly 1, between, saturated at 3.
  const SampleWeighting w = computed(WeightingMode::kNsr, kBatchB);
  expect_near(w.critic_weights(), vec({1, 1, 1, 1, 1.7142845f, 3}), 1e-6, "critic");
  EXPECT_EQ(w.critic_weights()[3], 1.0f);  // exactly at the mean
  EXPECT_EQ(w.critic_weights()[5], 3.0f);  // saturated
  EXPECT_NEAR(w.novelty_mean(), 1.0, 1e-12);
  EXPECT_NEAR(w.novelty_std(), std::sqrt(0.35), 1e-12);
}

TEST(SampleWeightingTest, NsrDividesByStdTwiceButZscoreOnce) {
  // D: s = 3.1622777. nsr: 1 + 9 / (10 + 3.2e-6) = 1.8999997. nsr_zscore: 1 + 9 / 3.1622787
  // = 3.846 → saturated at 3. Below the mean both give 1.
  Vector nsr_expected = Vector::Ones(10);
  nsr_expected[9] = 1.8999997f;
  Vector zscore_expected = Vector::Ones(10);
  zscore_expected[9] = 3.0f;
  expect_near(computed(WeightingMode::kNsr, kBatchD).critic_weights(), nsr_expected, 1e-6, "nsr");
  expect_near(computed(WeightingMode::kNsrZscore, kBatchD).critic_weights(), zscore_expected, 0.0,
              "nsr_zscore");
}

TEST(SampleWeightingTest, NsrZscoreIsThePlainZscore) {
  // A: z = d / (s + ε) = d / 3.5355349: −0.849, −0.566, −0.283, 0, 1.6970558; + 1 and clamped:
  // 1, 1, 1, 1, 2.6970558.
  const SampleWeighting a = computed(WeightingMode::kNsrZscore, kBatchA);
  expect_near(a.critic_weights(), vec({1, 1, 1, 1, 2.6970558f}), 1e-6, "A");
  expect_equal(a.actor_weights(), a.critic_weights(), "A actor = critic");
  // B: z = d / 0.5916090: 1.25 → 0.4225764, 2 → 1.6903057; + 1: 1.4225764, 2.6903057.
  const SampleWeighting b = computed(WeightingMode::kNsrZscore, kBatchB);
  expect_near(b.critic_weights(), vec({1, 1, 1, 1, 1.4225764f, 2.6903057f}), 1e-6, "B");
}

TEST(SampleWeightingTest, MeanIsOneScalarForAllSamples) {
  // B: the nsr weights 1, 1, 1, 1, 1.7142845, 3 average to 8.7142845 / 6 = 1.4523808.
  const SampleWeighting b = computed(WeightingMode::kMean, kBatchB);
  expect_near(b.critic_weights(), Vector::Constant(6, 1.4523808f), 1e-6, "B");
  expect_equal(b.actor_weights(), b.critic_weights(), "actor = critic");
  EXPECT_NEAR(b.mean(), 1.4523808, 1e-6);
  EXPECT_NEAR(b.max(), 1.4523808, 1e-6);
  // A: (4 + 1.4799999) / 5 = 1.0959999.
  expect_near(computed(WeightingMode::kMean, kBatchA).critic_weights(),
              Vector::Constant(5, 1.0959999f), 1e-6, "A");
}

// ---------------------------------------------------------------------------------------------
// Counts (train_counts)
// ---------------------------------------------------------------------------------------------

TEST(SampleWeightingTest, CountsAndTheirThreeMasks) {
  // C: z / s = −3.2, −1.6, 0, 1.6, 3.2 → trunc −3, −1, 0, 1, 3 → + 1: −2, 0, 1, 2, 4 →
  // clamped to [1, 3]: 1, 1, 1, 2, 3. Masks [c − k > 0]: k = 0 all, k = 1 the last two,
  // k = 2 the last one.
  const SampleWeighting w = computed(WeightingMode::kCounts, kBatchC);
  ASSERT_EQ(w.passes(), 3);
  expect_near(w.counts(), vec({1, 1, 1, 2, 3}), 0.0, "counts");
  expect_equal(w.reference_weights(), w.counts(), "reference = counts");
  const Vector masks[3] = {vec({1, 1, 1, 1, 1}), vec({0, 0, 0, 1, 1}), vec({0, 0, 0, 0, 1})};
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE("pass " + std::to_string(k));
    expect_near(w.critic_weights(k), masks[k], 0.0, "critic");
    expect_near(w.actor_weights(k), masks[k], 0.0, "actor");
    expect_near(w.action_penalty_weights(k), masks[k], 0.0, "penalty");
  }
  EXPECT_FLOAT_EQ(w.mean(), 8.0f / 5.0f);
  EXPECT_EQ(w.max(), 3.0f);
}

TEST(SampleWeightingTest, CountsTruncateTowardZero) {
  // B: z / s = −2.14, −0.71, −0.71, 0, 0.71, 2.86 → trunc −2, 0, 0, 0, 0, 2.
  // Defaults (bias 1, clamp [1, 3]): 1, 1, 1, 1, 1, 3: an above-mean sample with 0 < z / s < 1
  // gets one pass only.
  expect_near(computed(WeightingMode::kCounts, kBatchB).counts(), vec({1, 1, 1, 1, 1, 3}), 0.0,
              "defaults");
  // With the lower clamp at 0 the negative side shows the rounding: trunc(−0.71) = 0 → count 1
  // (floor would give −1 → 0), trunc(−2.14) = −2 → −1 → clamped to 0.
  WeightingParameters parameters;
  parameters.min = 0.0f;
  const SampleWeighting w = computed(WeightingMode::kCounts, kBatchB, 1, parameters);
  expect_near(w.counts(), vec({0, 1, 1, 1, 1, 3}), 0.0, "min 0");
  expect_near(w.critic_weights(0), vec({0, 1, 1, 1, 1, 1}), 0.0, "pass 0 leaves out count 0");
  // A: z / s ≤ 0.48 → every count 1, passes 1 and 2 all zero (they still run in the learner).
  const SampleWeighting a = computed(WeightingMode::kCounts, kBatchA);
  expect_near(a.counts(), Vector::Ones(5), 0.0, "A counts");
  expect_near(a.critic_weights(1), Vector::Zero(5), 0.0, "A pass 1");
  expect_near(a.critic_weights(2), Vector::Zero(5), 0.0, "A pass 2");
}

TEST(SampleWeightingTest, FillPassMask) {
  const Vector counts = vec({1, 2, 3, 0, 2.5f});
  Vector mask(5);
  SampleWeighting::fill_pass_mask(counts, 0, mask);
  expect_near(mask, vec({1, 1, 1, 0, 1}), 0.0, "pass 0");
  SampleWeighting::fill_pass_mask(counts, 1, mask);
  expect_near(mask, vec({0, 1, 1, 0, 1}), 0.0, "pass 1");
  SampleWeighting::fill_pass_mask(counts, 2, mask);
  expect_near(mask, vec({0, 0, 1, 0, 1}), 0.0, "pass 2");
  Vector wrong(4);
  EXPECT_THROW(SampleWeighting::fill_pass_mask(counts, 0, wrong), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Random modes
// ---------------------------------------------------------------------------------------------

// B's nsr weights 1, 1, 1, 1, 1.7142845, 3: mean μ = 1.4523808; deviations −0.4523808 (×4),
// 0.2619037, 1.5476192; squares 0.2046484 (×4), 0.0685936, 2.3951251, sum 3.2823123;
// unbiased variance 3.2823123 / 5 = 0.6564625, σ = 0.8102237.
constexpr double kMuB = 1.4523808;
constexpr double kSigmaB = 0.8102237;

TEST(SampleWeightingTest, RandomDrawsOneNormalPerSampleInOrder) {
  SampleWeighting w(WeightingMode::kRandom, {}, 16);
  Random rng(42);
  Random replay(42);
  for (int update = 0; update < 3; ++update) {
    w.compute(kBatchB, rng);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(w.critic_weights()[i], kMuB + kSigmaB * replay.normal(), 1e-5);
    }
    expect_equal(w.actor_weights(), w.critic_weights(), "actor = critic");
    expect_equal(w.reference_weights(), w.critic_weights(), "reference = critic");
    expect_near(w.action_penalty_weights(), Vector::Ones(6), 0.0, "penalty");
  }
  EXPECT_EQ(rng.save(), replay.save());
}

TEST(SampleWeightingTest, RandomMatchesTheNsrMeanAndStdAndIsNotClamped) {
  SampleWeighting w(WeightingMode::kRandom, {}, 16);
  Random rng(7);
  constexpr int kUpdates = 4000;  // 24 000 draws: the sample mean's std is 0.8102 / 155 = 0.005
  double sum = 0.0;
  double squares = 0.0;
  float lowest = 1e9f;
  float highest = -1e9f;
  for (int update = 0; update < kUpdates; ++update) {
    w.compute(kBatchB, rng);
    for (int i = 0; i < 6; ++i) {
      const double x = w.critic_weights()[i];
      sum += x;
      squares += x * x;
      lowest = std::min(lowest, float(x));
      highest = std::max(highest, float(x));
    }
  }
  const double count = 6.0 * kUpdates;
  const double mean = sum / count;
  const double std = std::sqrt((squares - count * mean * mean) / (count - 1));
  EXPECT_NEAR(mean, kMuB, 0.02);
  EXPECT_NEAR(std, kSigmaB, 0.02);
  // Not clamped: P(w < 0) = Φ(−1.79) ≈ 3.7 %, P(w > 3) = Φ(−1.91) ≈ 2.8 %.
  EXPECT_LT(lowest, 0.0f);
  EXPECT_GT(highest, 3.0f);
}

TEST(SampleWeightingTest, RandomScalarFoldsTheBroadcast) {
  // The same seed gives the same draws u as "random"; the critic weight is the constant
  // sqrt(mean(u²)) and the actor weight the constant mean(u).
  SampleWeighting scalar(WeightingMode::kRandomScalar, {}, 16);
  SampleWeighting per_sample(WeightingMode::kRandom, {}, 16);
  Random rng_scalar(3);
  Random rng_per_sample(3);
  double actor_sum = 0.0;
  double critic_square_sum = 0.0;
  constexpr int kUpdates = 4000;
  for (int update = 0; update < kUpdates; ++update) {
    scalar.compute(kBatchB, rng_scalar);
    per_sample.compute(kBatchB, rng_per_sample);
    ConstVectorRef u = scalar.reference_weights();
    expect_equal(u, per_sample.reference_weights(), "draws");
    double sum = 0.0;
    double sum2 = 0.0;
    for (int j = 0; j < 6; ++j) {
      sum += u[j];
      sum2 += double(u[j]) * u[j];
    }
    const float critic = float(std::sqrt(sum2 / 6));
    const float actor = float(sum / 6);
    for (int i = 0; i < 6; ++i) {
      ASSERT_FLOAT_EQ(scalar.critic_weights()[i], critic);
      ASSERT_FLOAT_EQ(scalar.actor_weights()[i], actor);
      ASSERT_EQ(scalar.action_penalty_weights()[i], 1.0f);
    }
    actor_sum += actor;
    critic_square_sum += double(critic) * critic;
  }
  // E[mean(u)] = μ = 1.4523808; E[mean(u²)] = μ² + σ² = 2.1094099 + 0.6564625 = 2.7658724.
  EXPECT_NEAR(actor_sum / kUpdates, kMuB, 0.02);
  EXPECT_NEAR(critic_square_sum / kUpdates, kMuB * kMuB + kSigmaB * kSigmaB, 0.05);
}

TEST(SampleWeightingTest, SameSeedSameWeightsOtherSeedOther) {
  for (WeightingMode mode : {WeightingMode::kRandom, WeightingMode::kRandomScalar}) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    SampleWeighting a(mode, {}, 16);
    SampleWeighting b(mode, {}, 16);
    SampleWeighting c(mode, {}, 16);
    Random rng_a(11);
    Random rng_b(11);
    Random rng_c(12);
    for (int update = 0; update < 5; ++update) {
      a.compute(kBatchC, rng_a);
      b.compute(kBatchC, rng_b);
      c.compute(kBatchC, rng_c);
      expect_equal(a.critic_weights(), b.critic_weights(), "critic");
      expect_equal(a.actor_weights(), b.actor_weights(), "actor");
      expect_equal(a.reference_weights(), b.reference_weights(), "reference");
      EXPECT_NE(a.reference_weights()[0], c.reference_weights()[0]);
    }
  }
}

TEST(SampleWeightingTest, DeterministicModesDrawNothing) {
  for (WeightingMode mode : {WeightingMode::kNone, WeightingMode::kNsr, WeightingMode::kNsrZscore,
                             WeightingMode::kMean, WeightingMode::kCounts}) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    SampleWeighting w(mode, {}, 16);
    Random rng(5);
    const std::string before = rng.save();
    w.compute(kBatchB, rng);
    EXPECT_EQ(rng.save(), before);
  }
}

// ---------------------------------------------------------------------------------------------
// Zero std, batch sizes, errors
// ---------------------------------------------------------------------------------------------

TEST(SampleWeightingTest, EqualNoveltiesGiveTheClampedBias) {
  // s = 0: the reference would compute 0 / 0; here every sample sits at the mean (z = 0), so
  // every weight is clamp(bias, 1, 3) = 1, the random modes draw exactly 1, and all counts are 1.
  const Vector equal = Vector::Constant(4, 0.5f);
  for (WeightingMode mode : kWeightingModes) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    const SampleWeighting w = computed(mode, equal);
    EXPECT_EQ(w.novelty_std(), 0.0);
    expect_near(w.critic_weights(), Vector::Ones(4), 0.0, "critic");
    expect_near(w.actor_weights(), Vector::Ones(4), 0.0, "actor");
    expect_near(w.reference_weights(), Vector::Ones(4), 0.0, "reference");
  }
  // With bias 2 the clamped bias is 2; counts 2 give passes 0 and 1 to everyone.
  WeightingParameters bias2;
  bias2.bias = 2.0f;
  expect_near(computed(WeightingMode::kNsr, equal, 1, bias2).critic_weights(),
              Vector::Constant(4, 2.0f), 0.0, "nsr bias 2");
  const SampleWeighting counts = computed(WeightingMode::kCounts, equal, 1, bias2);
  expect_near(counts.counts(), Vector::Constant(4, 2.0f), 0.0, "counts bias 2");
  expect_near(counts.critic_weights(1), Vector::Ones(4), 0.0, "counts bias 2 pass 1");
  expect_near(counts.critic_weights(2), Vector::Zero(4), 0.0, "counts bias 2 pass 2");
  // Bias 5 is clamped to 3.
  WeightingParameters bias5;
  bias5.bias = 5.0f;
  expect_near(computed(WeightingMode::kNsrZscore, equal, 1, bias5).critic_weights(),
              Vector::Constant(4, 3.0f), 0.0, "nsr_zscore bias 5");
}

TEST(SampleWeightingTest, OneSampleBatchHasZeroStd) {
  // N = 1: the unbiased std divides by N − 1 = 0; it is taken as s = 0.
  for (WeightingMode mode : kWeightingModes) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    const SampleWeighting w = computed(mode, vec({7}));
    EXPECT_EQ(w.novelty_mean(), 7.0);
    EXPECT_EQ(w.novelty_std(), 0.0);
    expect_near(w.critic_weights(), Vector::Ones(1), 0.0, "critic");
    expect_near(w.actor_weights(), Vector::Ones(1), 0.0, "actor");
  }
}

TEST(SampleWeightingTest, TinyStdSaturatesWithoutNan) {
  // Novelties 1 and 1 + 2^-20: s ≈ 6.7e-7, so z / s is of order 1e6: the upper sample saturates
  // at 3, the lower one is clamped to 1.
  const Vector tiny = vec({1.0f, 1.0f + 0x1.0p-20f});
  for (WeightingMode mode : {WeightingMode::kNsr, WeightingMode::kCounts}) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    expect_near(computed(mode, tiny).reference_weights(), vec({1, 3}), 0.0, "weights");
  }
}

TEST(SampleWeightingTest, NonFiniteNoveltyFallsBackToTheClampedBias) {
  // A NaN novelty makes m and s NaN: the weights are those of s = 0 (all 1), and the NaN shows in
  // novelty_std() for the caller's checks.
  const Vector broken = vec({1, std::numeric_limits<float>::quiet_NaN(), 3});
  for (WeightingMode mode : kWeightingModes) {
    SCOPED_TRACE(std::string(weighting_mode_name(mode)));
    const SampleWeighting w = computed(mode, broken);
    EXPECT_TRUE(std::isnan(w.novelty_std()));
    expect_near(w.critic_weights(), Vector::Ones(3), 0.0, "critic");
    expect_near(w.actor_weights(), Vector::Ones(3), 0.0, "actor");
  }
}

TEST(SampleWeightingTest, ViewsFollowTheBatchSize) {
  SampleWeighting w(WeightingMode::kCounts, {}, 10);
  Random rng(0);
  EXPECT_EQ(w.batch_size(), 0);
  EXPECT_EQ(w.critic_weights().size(), 0);
  w.compute(kBatchD, rng);
  EXPECT_EQ(w.batch_size(), 10);
  EXPECT_EQ(w.critic_weights(2).size(), 10);
  w.compute(kBatchC, rng);
  EXPECT_EQ(w.batch_size(), 5);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(w.critic_weights(k).size(), 5);
    EXPECT_EQ(w.actor_weights(k).size(), 5);
    EXPECT_EQ(w.action_penalty_weights(k).size(), 5);
  }
  expect_near(w.counts(), vec({1, 1, 1, 2, 3}), 0.0, "counts of C after D");
}

TEST(SampleWeightingTest, Errors) {
  EXPECT_THROW(SampleWeighting(WeightingMode::kNsr, {}, 0), std::invalid_argument);
  WeightingParameters inverted;
  inverted.min = 3.0f;
  inverted.max = 1.0f;
  EXPECT_THROW(SampleWeighting(WeightingMode::kNsr, inverted, 4), std::invalid_argument);
  WeightingParameters not_finite;
  not_finite.bias = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(SampleWeighting(WeightingMode::kNsr, not_finite, 4), std::invalid_argument);
  WeightingParameters negative_epsilon;
  negative_epsilon.std_epsilon = -1.0f;
  EXPECT_THROW(SampleWeighting(WeightingMode::kNsr, negative_epsilon, 4), std::invalid_argument);

  SampleWeighting w(WeightingMode::kNsr, {}, 4);
  Random rng(0);
  EXPECT_THROW(w.compute(Vector(0), rng), std::invalid_argument);
  EXPECT_THROW(w.compute(kBatchA, rng), std::invalid_argument);  // 5 > 4
  w.compute(vec({1, 2, 3}), rng);
  EXPECT_THROW(w.critic_weights(1), std::out_of_range);
  EXPECT_THROW(w.actor_weights(-1), std::out_of_range);
  EXPECT_THROW(w.action_penalty_weights(1), std::out_of_range);
  EXPECT_THROW(w.counts(), std::logic_error);

  SampleWeighting counts(WeightingMode::kCounts, {}, 4);
  EXPECT_THROW(counts.critic_weights(3), std::out_of_range);
}

}  // namespace
}  // namespace nsr::rl
