#include "rl/sample_weighting.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace nsr::rl {
namespace {

// The reference's z-score (x − m) / (s + ε); 0 when s = 0 (every sample taken to be at the mean,
// where the reference would compute 0 / 0).
double z_score(double x, double m, double s, double epsilon) {
  return s > 0.0 ? (x - m) / (s + epsilon) : 0.0;
}

// The reference's doubly scaled z-score z / s = (x − m) / (s·(s + ε)); 0 when s = 0.
double nsr_score(double x, double m, double s, double epsilon) {
  return s > 0.0 ? z_score(x, m, s, epsilon) / s : 0.0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Modes
// ---------------------------------------------------------------------------------------------

std::string_view weighting_mode_name(WeightingMode mode) {
  switch (mode) {
    case WeightingMode::kNone:
      return "none";
    case WeightingMode::kNsr:
      return "nsr";
    case WeightingMode::kNsrZscore:
      return "nsr_zscore";
    case WeightingMode::kMean:
      return "mean";
    case WeightingMode::kRandom:
      return "random";
    case WeightingMode::kRandomScalar:
      return "random_scalar";
    case WeightingMode::kCounts:
      return "counts";
  }
  throw std::invalid_argument("weighting_mode_name: not a WeightingMode (" +
                              std::to_string(static_cast<int>(mode)) + ")");
}

WeightingMode parse_weighting_mode(std::string_view name) {
  for (WeightingMode mode : kWeightingModes) {
    if (weighting_mode_name(mode) == name) return mode;
  }
  std::string valid;
  for (WeightingMode mode : kWeightingModes) {
    if (!valid.empty()) valid += ", ";
    valid += weighting_mode_name(mode);
  }
  throw std::invalid_argument("unknown sample weighting mode '" + std::string(name) +
                              "' (valid: " + valid + ")");
}

// ---------------------------------------------------------------------------------------------
// SampleWeighting: construction
// ---------------------------------------------------------------------------------------------

SampleWeighting::SampleWeighting(WeightingMode mode, WeightingParameters parameters, int max_batch)
    : mode_(mode), parameters_(parameters), max_batch_(max_batch) {
  weighting_mode_name(mode);  // rejects values outside the enumeration
  if (max_batch < 1) {
    throw std::invalid_argument("SampleWeighting: max_batch must be at least 1 (got " +
                                std::to_string(max_batch) + ")");
  }
  if (!std::isfinite(parameters.bias) || !std::isfinite(parameters.min) ||
      !std::isfinite(parameters.max) || !std::isfinite(parameters.std_epsilon)) {
    throw std::invalid_argument("SampleWeighting: bias, min, max and std_epsilon must be finite");
  }
  if (parameters.min > parameters.max) {
    throw std::invalid_argument("SampleWeighting: min (" + std::to_string(parameters.min) +
                                ") is above max (" + std::to_string(parameters.max) + ")");
  }
  if (parameters.std_epsilon < 0.0f) {
    throw std::invalid_argument("SampleWeighting: std_epsilon must not be negative");
  }
  reference_ = Vector::Zero(max_batch);
  pass_weights_ = Matrix::Zero(max_batch, passes());
  if (mode == WeightingMode::kRandomScalar) actor_weights_ = Vector::Zero(max_batch);
  ones_ = Vector::Ones(max_batch);
}

// ---------------------------------------------------------------------------------------------
// SampleWeighting: one update
// ---------------------------------------------------------------------------------------------

void SampleWeighting::compute(ConstVectorRef novelty, Random& rng) {
  const int n = static_cast<int>(novelty.size());
  if (n < 1 || n > max_batch_) {
    throw std::invalid_argument("SampleWeighting::compute: batch of " + std::to_string(n) +
                                " novelties, expected 1 to " + std::to_string(max_batch_));
  }
  batch_size_ = n;
  compute_batch_statistics(novelty);

  const double s = novelty_std_;
  const double epsilon = parameters_.std_epsilon;
  const double bias = parameters_.bias;
  const double low = parameters_.min;
  const double high = parameters_.max;

  auto reference = reference_.head(n);
  auto weights = pass_weights_.col(0).head(n);  // critic (and actor) weights of pass 0
  switch (mode_) {
    case WeightingMode::kNone:
      reference.setOnes();
      weights.setOnes();
      break;

    case WeightingMode::kNsr:
      fill_nsr_weights(novelty, reference);
      weights = reference;
      break;

    case WeightingMode::kNsrZscore:
      // The paper's plain z-score; s = 0 means every sample is at the mean (z = 0).
      for (int i = 0; i < n; ++i) {
        const double z = z_score(novelty[i], novelty_mean_, s, epsilon);
        reference[i] = static_cast<float>(std::clamp(z + bias, low, high));
      }
      weights = reference;
      break;

    case WeightingMode::kMean: {
      fill_nsr_weights(novelty, reference);
      double total = 0.0;
      for (int i = 0; i < n; ++i) total += reference[i];
      reference.setConstant(static_cast<float>(total / n));
      weights = reference;
      break;
    }

    case WeightingMode::kRandom:
    case WeightingMode::kRandomScalar:
      fill_random_weights(novelty, rng);
      break;

    case WeightingMode::kCounts:
      fill_count_weights(novelty);
      break;
  }

  weight_mean_ = reference.mean();
  weight_max_ = reference.maxCoeff();
}

void SampleWeighting::compute_batch_statistics(ConstVectorRef novelty) {
  // Batch statistics in double, two passes: m = mean(n), s = unbiased (N - 1) std. A batch of
  // one sample has no unbiased std (the reference gets NaN); it is given s = 0.
  const int n = static_cast<int>(novelty.size());
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += novelty[i];
  novelty_mean_ = sum / n;
  double squares = 0.0;
  for (int i = 0; i < n; ++i) {
    const double deviation = novelty[i] - novelty_mean_;
    squares += deviation * deviation;
  }
  novelty_std_ = n > 1 ? std::sqrt(squares / (n - 1)) : 0.0;
}

void SampleWeighting::fill_random_weights(ConstVectorRef novelty, Random& rng) {
  const int n = static_cast<int>(novelty.size());
  auto reference = reference_.head(n);
  auto weights = pass_weights_.col(0).head(n);
  // The nsr weights (in the pass-0 column as scratch) give the Normal's mean and unbiased
  // std; the draws replace them and are not clamped.
  fill_nsr_weights(novelty, weights);
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += weights[i];
  const double mean = total / n;
  double spread = 0.0;
  for (int i = 0; i < n; ++i) spread += (weights[i] - mean) * (weights[i] - mean);
  const double std = n > 1 ? std::sqrt(spread / (n - 1)) : 0.0;
  draw_normal(mean, std, rng, reference);
  if (mode_ == WeightingMode::kRandom) {
    weights = reference;
    return;
  }
  // Why constants: the reference multiplies the (B,) draws u with the (B, 1) TD error and
  // Q columns, which broadcasts to B x B matrices with entries δ_i·u_j and Q_i·u_j, and
  // their means factorise:
  //   critic: mean_ij (δ_i·u_j)² = mean_i δ_i² · mean_j u_j²,
  //   actor:  mean_ij Q_i·u_j    = mean_i Q_i · mean_j u_j.
  // With u a constant, the same losses and gradients come from the per-sample form
  // mean_i (c_i·δ_i)² and mean_i a_i·Q_i with constant vectors c = sqrt(mean(u²)) (the
  // critic weight is squared with δ) and a = mean(u).
  double sum_u = 0.0;
  double sum_u2 = 0.0;
  for (int i = 0; i < n; ++i) {
    sum_u += reference[i];
    sum_u2 += double(reference[i]) * reference[i];
  }
  weights.setConstant(static_cast<float>(std::sqrt(sum_u2 / n)));
  actor_weights_.head(n).setConstant(static_cast<float>(sum_u / n));
}

void SampleWeighting::fill_count_weights(ConstVectorRef novelty) {
  const int n = static_cast<int>(novelty.size());
  auto reference = reference_.head(n);
  // c_i = clamp(trunc(z_i / s) + bias, min, max), trunc toward zero as torch's .int();
  // s = 0 means every sample is at the mean (z / s taken as 0).
  for (int i = 0; i < n; ++i) {
    const double scaled =
        nsr_score(novelty[i], novelty_mean_, novelty_std_, parameters_.std_epsilon);
    reference[i] = static_cast<float>(std::clamp(std::trunc(scaled) + parameters_.bias,
                                                 double(parameters_.min), double(parameters_.max)));
  }
  for (int k = 0; k < kCountPasses; ++k) {
    fill_pass_mask(reference, k, pass_weights_.col(k).head(n));
  }
}

void SampleWeighting::fill_nsr_weights(ConstVectorRef novelty, VectorRef out) const {
  // As coded in the reference: the z-score (n − m) / (s + ε) divided by s once more, then the
  // bias and the clamp.
  for (Eigen::Index i = 0; i < novelty.size(); ++i) {
    const double scaled =
        nsr_score(novelty[i], novelty_mean_, novelty_std_, parameters_.std_epsilon);
    out[i] = static_cast<float>(std::clamp(scaled + double(parameters_.bias),
                                           double(parameters_.min), double(parameters_.max)));
  }
}

void SampleWeighting::draw_normal(double mean, double std, Random& rng, VectorRef out) {
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    out[i] = static_cast<float>(mean + std * rng.normal());
  }
}

void SampleWeighting::fill_pass_mask(ConstVectorRef counts, int pass, VectorRef mask) {
  if (mask.size() != counts.size()) {
    throw std::invalid_argument("SampleWeighting::fill_pass_mask: mask of " +
                                std::to_string(mask.size()) + " values for " +
                                std::to_string(counts.size()) + " counts");
  }
  for (Eigen::Index i = 0; i < counts.size(); ++i) {
    mask[i] = counts[i] - static_cast<float>(pass) > 0.0f ? 1.0f : 0.0f;
  }
}

// ---------------------------------------------------------------------------------------------
// SampleWeighting: results
// ---------------------------------------------------------------------------------------------

void SampleWeighting::check_pass(int pass, const char* what) const {
  if (pass < 0 || pass >= passes()) {
    throw std::out_of_range(std::string("SampleWeighting::") + what + ": pass " +
                            std::to_string(pass) + " of a mode with " + std::to_string(passes()) +
                            " pass(es)");
  }
}

ConstVectorRef SampleWeighting::critic_weights(int pass) const {
  check_pass(pass, "critic_weights");
  return pass_weights_.col(pass).head(batch_size_);
}

ConstVectorRef SampleWeighting::actor_weights(int pass) const {
  check_pass(pass, "actor_weights");
  if (mode_ == WeightingMode::kRandomScalar) return actor_weights_.head(batch_size_);
  return pass_weights_.col(pass).head(batch_size_);
}

ConstVectorRef SampleWeighting::action_penalty_weights(int pass) const {
  check_pass(pass, "action_penalty_weights");
  if (mode_ == WeightingMode::kCounts) return pass_weights_.col(pass).head(batch_size_);
  return ones_.head(batch_size_);
}

ConstVectorRef SampleWeighting::reference_weights() const { return reference_.head(batch_size_); }

ConstVectorRef SampleWeighting::counts() const {
  if (mode_ != WeightingMode::kCounts) {
    throw std::logic_error("SampleWeighting::counts: mode '" +
                           std::string(weighting_mode_name(mode_)) + "' has no counts");
  }
  return reference_.head(batch_size_);
}

}  // namespace nsr::rl
