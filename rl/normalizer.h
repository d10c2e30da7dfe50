#pragma once
// The running input normaliser of DDPG+HER (the NSR reference's normalizer.py): per-feature mean
// and standard deviation from all samples seen so far, and the clipped z-score of network inputs.
// Samples are first added to local sums; once per cycle the (worker-averaged) local sums are added
// to the totals and the statistics recomputed. One normaliser per input (observation, goal).

#include <Eigen/Core>
#include <istream>
#include <ostream>
#include <span>

#include "rl/tensor.h"

namespace nsr::rl {

class Normalizer {
 public:
  // ------------------------------------------------------------------------ types
  // What one worker accumulated since the last recompute: per-feature sums of x and x^2 and the
  // number of samples. Kept in double (see the note on accuracy in normalizer.cpp).
  struct LocalStatistics {
    Eigen::VectorXd sum;
    Eigen::VectorXd sumsq;
    double count = 0.0;
  };

  // ------------------------------------------------------------------------ construction
  // A normaliser of inputs with `size` features: mean 0, std 1, total count 1, empty locals.
  // `eps` is the floor of the standard deviation, `clip` the bound of the normalised value.
  // Throws std::invalid_argument for size < 1, eps <= 0 or clip <= 0.
  explicit Normalizer(int size, float eps = 0.01f, float clip = 5.0f);

  // ------------------------------------------------------------------------ statistics
  // Adds the columns of `samples` (size x n, one sample per column) to the local sums; callers
  // clip raw values first (clip_raw). Throws std::invalid_argument on a wrong row count.
  // Allocates nothing.
  void accumulate(ConstMatrixRef samples);
  // The local sums since the last clear_local().
  const LocalStatistics& local() const { return local_; }
  // Zeroes the local sums and count.
  void clear_local();
  // Adds (worker-averaged) local statistics to the totals and recomputes mean and std:
  // mean = total_sum / total_count, std = sqrt(max(eps^2, total_sumsq / total_count - mean^2)).
  // Throws std::invalid_argument on a wrong size. Allocates nothing.
  void add_to_totals(const LocalStatistics& averaged);
  // The one-process update: adds local() / num_workers to the totals, then clears the locals.
  // With one worker this is the reference's recompute_stats; with a normaliser shared by K
  // virtual workers that all accumulated into it, num_workers = K gives the MPI average
  // (sum / K of each local quantity). Throws std::invalid_argument for num_workers < 1.
  void recompute_stats(int num_workers = 1);
  // The element-wise average of several workers' local statistics (what the MPI allreduce
  // SUM / world size gives). Throws std::invalid_argument for no workers or unequal sizes.
  static LocalStatistics average(std::span<const LocalStatistics* const> workers);

  // ------------------------------------------------------------------------ normalising
  // out = clip((raw - mean) / std, -clip, clip) per element; raw and out are size x n and may be
  // the same matrix. Throws std::invalid_argument on a wrong shape. Allocates nothing.
  void normalize(ConstMatrixRef raw, MatrixRef out) const;
  // Clips every element of x to [-limit, limit] in place (the ±200 clip of raw observations
  // and goals before they are accumulated or normalised).
  static void clip_raw(MatrixRef x, float limit = 200.0f);

  // ------------------------------------------------------------------------ access
  int size() const { return size_; }
  float eps() const { return eps_; }
  float clip() const { return clip_; }
  // The current statistics (float32, as the networks use them).
  const Vector& mean() const { return mean_; }
  const Vector& std() const { return std_; }
  // Samples in the totals, plus the initial 1.
  double total_count() const { return total_count_; }
  const Eigen::VectorXd& total_sum() const { return total_sum_; }
  const Eigen::VectorXd& total_sumsq() const { return total_sumsq_; }

  // ------------------------------------------------------------------------ checkpoints
  // Writes all state (settings, locals, totals, mean, std) as raw binary.
  void save(std::ostream& out) const;
  // Reads what save() wrote. Throws std::runtime_error if the record is not a normaliser's, was
  // written with another size, eps or clip, or is truncated; the state is unchanged then.
  void load(std::istream& in);

 private:
  void recompute_mean_and_std();

  int size_;
  float eps_;
  float clip_;
  LocalStatistics local_;
  Eigen::VectorXd total_sum_;
  Eigen::VectorXd total_sumsq_;
  double total_count_ = 1.0;  // starts at 1, as in the reference
  Vector mean_;               // starts at 0
  Vector std_;                // starts at 1
};

}  // namespace nsr::rl
