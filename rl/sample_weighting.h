#pragma once
// The per-update loss weights of NSR (Novelty-guided Sample Reuse; the paper "Novelty-based
// Sample Reuse for Continuous Robotics Control", arXiv:2410.13490) and of its ablations (the
// --rnd_weights_used modes of the NSR reference's agent.py): turns a batch's RND novelty vector n
// (n_i = the sum of squared RND differences of sample i) into the constant weights that the
// learner puts into one update.
//
// How the learner uses them, for pass k = 0 .. passes() - 1 of an update:
//   critic loss  L_Q = mean_i (c_i · δ_i)²                  c = critic_weights(k), δ = y − Q
//   actor loss   L_π = −mean_i a_i · Q_i + mean_ij p_i · π_ij²   a = actor_weights(k),
//                                                               p = action_penalty_weights(k)
// The critic weight sits inside the square. The weights are constants (no gradient flows into
// them). For every mode except kRandomScalar, critic and actor weights are the same vector; p is
// all ones (the unweighted action L2 term) except in kCounts, where it is the pass mask. Only
// kCounts has more than one pass (3).
//
// Numerics: the batch statistics (mean, unbiased std) and the per-sample formulas are evaluated
// in double, the weights are stored as float32. The reference computes in float32, so results
// can differ from it in the last float bits (and a count can flip where z/s lies within float
// rounding of an integer). compute() allocates nothing: all storage is sized to max_batch up
// front.

#include <array>
#include <string_view>

#include "rl/random.h"
#include "rl/tensor.h"

namespace nsr::rl {

// ---------------------------------------------------------------------------------------------
// Modes
// ---------------------------------------------------------------------------------------------

// How the novelty becomes loss weights. The reference's --rnd_weights_used names are given for
// each; the config names (parse_weighting_mode) are in quotes.
enum class WeightingMode {
  // "none": every weight 1, the DDPG-HER baseline (reference `not_used`). The RND is still run
  // and trained by the learner.
  kNone,
  // "nsr": the NSR weight as the reference codes it (`rnd_norm`, the default):
  // w = clamp((n − m) / (s·(s + ε)) + bias, min, max), i.e. the z-score divided by s again.
  kNsr,
  // "nsr_zscore": the NSR weight with a plain z-score, as the paper writes it (no reference
  // mode): w = clamp((n − m) / (s + ε) + bias, min, max).
  kNsrZscore,
  // "mean": the "nsr" weights replaced by their batch mean, one value for every sample
  // (`ablation_mean`).
  kMean,
  // "random": the per-sample ablation the paper describes: each w_i drawn from
  // Normal(mean(w_nsr), std(w_nsr)) (unbiased std), not clamped.
  kRandom,
  // "random_scalar": what the reference's `ablation_mean_distrib` effectively computes (the
  // B x B broadcast quirk of its agent.py): B draws u_j as in "random", folded into one critic
  // scalar sqrt(mean(u²)) and one actor scalar mean(u).
  kRandomScalar,
  // "counts": extra updates for novel samples (`train_counts` of the reference's agent.py): integer
  // counts c_i = clamp(trunc(z_i / s) + bias, min, max), then 3 passes, pass k weighting every term
  // by the mask M_i = [c_i − k > 0].
  kCounts,
};

// Every mode, in declaration order.
inline constexpr std::array<WeightingMode, 7> kWeightingModes = {
    WeightingMode::kNone,   WeightingMode::kNsr,    WeightingMode::kNsrZscore,
    WeightingMode::kMean,   WeightingMode::kRandom, WeightingMode::kRandomScalar,
    WeightingMode::kCounts,
};

// The mode of a config name ("none", "nsr", "nsr_zscore", "mean", "random", "random_scalar",
// "counts"). Throws std::invalid_argument, listing the valid names, on any other text.
WeightingMode parse_weighting_mode(std::string_view name);

// The config name of a mode (the inverse of parse_weighting_mode).
std::string_view weighting_mode_name(WeightingMode mode);

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

// The constants of the weight formulas; the defaults are the reference's (its main.py arguments).
struct WeightingParameters {
  float bias = 1.0f;          // added to the (scaled) z-score (--rnd_bias)
  float min = 1.0f;           // lower clamp of weights and counts (--rnd_norm_min)
  float max = 3.0f;           // upper clamp of weights and counts (--rnd_norm_max)
  float std_epsilon = 1e-6f;  // ε in the z-score denominator s + ε
};

// ---------------------------------------------------------------------------------------------
// SampleWeighting
// ---------------------------------------------------------------------------------------------

// The weights of one update, recomputed by compute() from each batch's novelty. The views it
// returns stay valid until the next compute() and cover the batch of that call.
class SampleWeighting {
 public:
  // Passes of an update in mode kCounts (always 3, whatever the clamp range).
  static constexpr int kCountPasses = 3;

  // A strategy for batches of at most `max_batch` samples. Throws std::invalid_argument when
  // max_batch < 1, when min > max, or when a parameter is not finite or ε is negative.
  SampleWeighting(WeightingMode mode, WeightingParameters parameters, int max_batch);

  // The mode.
  WeightingMode mode() const { return mode_; }
  // The formula constants.
  const WeightingParameters& parameters() const { return parameters_; }
  // The largest batch compute() accepts.
  int max_batch() const { return max_batch_; }
  // The number of passes (loss evaluations and optimiser steps) of one update: 3 in kCounts,
  // 1 otherwise.
  int passes() const { return mode_ == WeightingMode::kCounts ? kCountPasses : 1; }

  // Computes the weights of one update from the batch's novelties (1 to max_batch values,
  // otherwise std::invalid_argument). Only kRandom and kRandomScalar draw from `rng`: exactly
  // one normal draw per sample, in sample order, even when the std is 0; the other modes leave
  // it untouched.
  //
  // Batch statistics: m = mean(n), s = unbiased (N − 1) std of n. When s = 0 (all novelties
  // equal, or a batch of one sample, where the unbiased std is undefined) the reference would
  // divide 0 by 0 and produce NaN; here every sample is taken to sit at the mean, so z = 0 and
  // every "nsr"/"nsr_zscore"/count value is clamp(bias, min, max), which is 1 by default. So
  // "mean", "random" and "random_scalar" then start from constant weights (mean
  // clamp(bias, min, max), std 0) and their draws all equal that mean. For tiny s > 0 the
  // formulas apply as they are: samples above the mean saturate at max, those below at min,
  // those exactly at it get clamp(bias, min, max); no NaN arises. A non-finite novelty makes m
  // and s NaN; the weights are then those of s = 0 and novelty_std() reports the NaN.
  void compute(ConstVectorRef novelty, Random& rng);

  // The number of samples of the last compute() (0 before the first).
  int batch_size() const { return batch_size_; }

  // c: the critic weights of pass `pass` (one per sample, inside the square of the TD error).
  // Throws std::out_of_range unless 0 <= pass < passes().
  ConstVectorRef critic_weights(int pass = 0) const;
  // a: the actor weights of pass `pass` (one per sample, multiplying Q). The same values as
  // critic_weights(pass) in every mode except kRandomScalar. Throws std::out_of_range unless
  // 0 <= pass < passes().
  ConstVectorRef actor_weights(int pass = 0) const;
  // p: the per-sample weights of the action L2 term mean(p_i · π_ij²) of pass `pass`: all ones (the
  // term is unweighted), except in kCounts, where the reference masks it too (agent.py's
  // train_counts: −mean(M·Q) + mean(M·π²), both means over the whole batch). Throws
  // std::out_of_range unless 0 <= pass < passes().
  ConstVectorRef action_penalty_weights(int pass = 0) const;

  // The weight vector w as the reference forms it, one value per sample: ones ("none"), the
  // per-sample weights ("nsr", "nsr_zscore", "random"), the constant batch mean ("mean"), the
  // B draws u before the broadcast folds them ("random_scalar"), or the counts ("counts").
  ConstVectorRef reference_weights() const;
  // The counts c_i of the last compute(), as floats (integers for integer bias, min and max).
  // Throws std::logic_error unless the mode is kCounts.
  ConstVectorRef counts() const;

  // Fills `mask` with the mask of pass `pass` of kCounts, M_i = 1 if counts_i − pass > 0, else 0.
  // Throws std::invalid_argument when the sizes differ.
  static void fill_pass_mask(ConstVectorRef counts, int pass, VectorRef mask);

  // For logging: the mean and the maximum of reference_weights() (0 before the first compute).
  float mean() const { return weight_mean_; }
  float max() const { return weight_max_; }
  // For logging: the batch statistics m and s of the last compute's novelties (s = 0 for a
  // batch of one sample).
  double novelty_mean() const { return novelty_mean_; }
  double novelty_std() const { return novelty_std_; }

 private:
  // m and s of the batch `novelty` into novelty_mean_ and novelty_std_ (two passes, double).
  void compute_batch_statistics(ConstVectorRef novelty);
  // kRandom and kRandomScalar: Normal draws with the nsr weights' mean and std into
  // reference_, and the pass-0 (and, kRandomScalar, actor) weights from them.
  void fill_random_weights(ConstVectorRef novelty, Random& rng);
  // kCounts: the integer counts into reference_ and each pass's 0/1 mask into pass_weights_.
  void fill_count_weights(ConstVectorRef novelty);
  // The kNsr weights of `novelty` into `out`, from the stored m and s.
  void fill_nsr_weights(ConstVectorRef novelty, VectorRef out) const;
  // Draws `out`_i = mean + std · normal(), one draw per sample in order.
  static void draw_normal(double mean, double std, Random& rng, VectorRef out);
  // Checks 0 <= pass < passes().
  void check_pass(int pass, const char* what) const;

  WeightingMode mode_;              // the formula
  WeightingParameters parameters_;  // its constants
  int max_batch_;                   // storage size
  int batch_size_ = 0;              // samples of the last compute()

  Vector reference_;      // w as the reference forms it (see reference_weights())
  Matrix pass_weights_;   // max_batch x passes(): column k = critic (and actor) weights of pass k
  Vector actor_weights_;  // kRandomScalar only: the actor weights (max_batch), else empty
  Vector ones_;           // max_batch ones: the action penalty weights outside kCounts
  double novelty_mean_ = 0.0;  // m of the last batch
  double novelty_std_ = 0.0;   // s of the last batch
  float weight_mean_ = 0.0f;   // mean of reference_ over the batch
  float weight_max_ = 0.0f;    // max of reference_ over the batch
};

}  // namespace nsr::rl
