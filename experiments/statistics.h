#pragma once
// Statistics over seeds for the learning curves of the NSR figures: the mean and sample
// standard deviation, the interquartile mean (IQM), stratified percentile-bootstrap confidence
// intervals, and the tidy per-x aggregation that `nsr plot` writes.
//
// Definitions (the tests check each on hand-computed tables):
//   mean(v)        (1/n) sum v_i.
//   sample_std(v)  sqrt( sum (v_i - mean)^2 / (n - 1) ), the n-1 ("ddof=1") estimator; 0 for a
//                  single value (no spread can be estimated; a zero-width band, not NaN).
//   IQM(v)         the 25 %-trimmed mean exactly as rliable computes it (Agarwal et al. 2021,
//                  "Deep RL at the edge of the statistical precipice"; rliable's
//                  metrics.aggregate_iqm is scipy.stats.trim_mean(v, proportiontocut=0.25) on
//                  the flattened scores): sort v, drop g = floor(n / 4) values from EACH end,
//                  and take the plain mean of the n - 2g values left. There is no fractional
//                  weighting of boundary values: for n = 10, g = 2 and the mean of the middle 6
//                  values is taken; for n < 4, g = 0 and the IQM equals the mean.
//   Bootstrap CI   stratified percentile bootstrap (rliable's StratifiedBootstrap): the scores
//                  are strata (one per task), each a list of per-seed values. One resample
//                  draws, for every stratum independently, as many values as the stratum has,
//                  uniformly with replacement from that stratum only; the resampled strata are
//                  concatenated in stratum order and the statistic is recomputed on them. With
//                  B resamples (default 2000) the interval is [P(2.5), P(97.5)] of the B
//                  statistics (for confidence 0.95), where P is numpy.percentile's default
//                  "linear" percentile: sorted s_0..s_{B-1}, h = (B - 1) q / 100, P(q) =
//                  s_floor(h) + (h - floor(h)) (s_floor(h)+1 - s_floor(h)). The draws come from
//                  an explicitly seeded nsr::rl::Random, so an interval depends only on the
//                  scores, the statistic, B and the seed.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "rl/random.h"

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// Point statistics (each throws std::invalid_argument on an empty input)
// ---------------------------------------------------------------------------------------------

// The arithmetic mean.
double mean(std::span<const double> values);

// The sample standard deviation (divisor n - 1); 0 for a single value.
double sample_std(std::span<const double> values);

// The interquartile mean: the mean after dropping floor(n / 4) values from each end of the
// sorted values (scipy.stats.trim_mean(values, 0.25), as rliable).
double interquartile_mean(std::span<const double> values);

// numpy.percentile(values, q) with the default linear interpolation, q in [0, 100]. Throws
// std::invalid_argument on an empty input or q outside [0, 100].
double percentile(std::vector<double> values, double q);

// ---------------------------------------------------------------------------------------------
// Stratified bootstrap
// ---------------------------------------------------------------------------------------------

// Scores in strata: strata[s] holds the per-seed values of task s. Every stratum must be
// non-empty.
using Strata = std::vector<std::vector<double>>;

// A statistic of the pooled scores (the strata concatenated in order), e.g. the IQM.
using PooledStatistic = std::function<double(std::span<const double>)>;

// How to bootstrap.
struct BootstrapSettings {
  int resamples = 2000;      // B, at least 1
  std::uint64_t seed = 0;    // seed of the rl::Random that draws the resamples
  double confidence = 0.95;  // the interval covers the middle `confidence` of the resamples
};

// A point estimate with its interval.
struct ConfidenceInterval {
  double point = 0.0;  // the statistic on the original scores
  double low = 0.0;    // P(100 (1 - confidence) / 2) of the resampled statistics
  double high = 0.0;   // P(100 (1 + confidence) / 2)
};

// One stratified resample of `strata` drawn from `random`: for each stratum, as many values
// as it has, drawn uniformly with replacement from that stratum, concatenated in stratum order.
std::vector<double> stratified_resample(const Strata& strata, rl::Random& random);

// The statistic on `resamples` stratified resamples, in draw order. Throws
// std::invalid_argument when a stratum is empty, there are no strata, or resamples < 1.
std::vector<double> bootstrap_distribution(const Strata& strata, const PooledStatistic& statistic,
                                           int resamples, rl::Random& random);

// The statistic on the pooled scores and its stratified percentile-bootstrap interval (see the
// file comment). Throws std::invalid_argument on bad strata or settings (resamples < 1,
// confidence outside (0, 1)).
ConfidenceInterval stratified_bootstrap_interval(const Strata& strata,
                                                 const PooledStatistic& statistic,
                                                 const BootstrapSettings& settings);

// ---------------------------------------------------------------------------------------------
// Tidy per-x aggregation
// ---------------------------------------------------------------------------------------------

// One seed's learning curve: success rates at increasing x.
struct SeedCurve {
  std::string task;             // e.g. FetchPush
  std::string method;           // e.g. nsr
  std::vector<std::int64_t> x;  // x values (cycles, epochs or env steps), one per point
  std::vector<double> value;    // the score at each x (same length as x)
};

// Which statistic summarises the seeds at one x.
enum class SeedStatistic {
  kMeanStd,       // value = mean, band = mean -/+ sample std
  kIqmBootstrap,  // value = IQM, band = stratified bootstrap CI of the IQM
};

// How to aggregate.
struct AggregationSettings {
  SeedStatistic statistic = SeedStatistic::kMeanStd;  // the summary
  BootstrapSettings bootstrap;                        // kIqmBootstrap only
};

// One row of the tidy table: the summary over the seeds of (task, method) at x.
struct AggregatePoint {
  std::string task;  // the group
  std::string method;
  std::int64_t x = 0;  // the x value
  double value = 0.0;  // mean or IQM
  double low = 0.0;    // lower edge of the band
  double high = 0.0;   // upper edge of the band
  int n_seeds = 0;     // seeds of the group that have a point at x
};

// The bootstrap seed of the point (task, method, x): rl::derived_seed(seed, FNV-1a of
// "task\nmethod", x), so each point has its own stream and adding a group changes no other's.
std::uint64_t point_seed(std::uint64_t seed, const std::string& task, const std::string& method,
                         std::int64_t x);

// Groups the curves by (task, method) and summarises, at every x where at least one seed of
// the group has a point, the values of the seeds that have it (one stratum: the group's task).
// Runs of different lengths thus contribute where they have points, and n_seeds says how
// many did. Rows are sorted by task, method, x. Throws std::invalid_argument when a curve's x
// and value differ in length or a curve repeats an x.
std::vector<AggregatePoint> aggregate_curves(const std::vector<SeedCurve>& curves,
                                             const AggregationSettings& settings);

}  // namespace nsr::experiments
