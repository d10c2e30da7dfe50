// Statistics over seeds: mean, sample std, IQM, stratified bootstrap, per-x aggregation (see
// statistics.h for the definitions).

#include "experiments/statistics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace nsr::experiments {
namespace {

// Throws std::invalid_argument naming `what` when `values` is empty.
void require_values(std::span<const double> values, const char* what) {
  if (values.empty()) throw std::invalid_argument(std::string(what) + ": no values");
}

// Throws std::invalid_argument when `strata` is empty or has an empty stratum.
void require_strata(const Strata& strata) {
  if (strata.empty()) throw std::invalid_argument("bootstrap: no strata");
  for (std::size_t s = 0; s < strata.size(); ++s) {
    if (strata[s].empty()) {
      throw std::invalid_argument("bootstrap: stratum " + std::to_string(s) + " is empty");
    }
  }
}

// The strata concatenated in order.
std::vector<double> pooled(const Strata& strata) {
  std::vector<double> all;
  for (const std::vector<double>& stratum : strata)
    all.insert(all.end(), stratum.begin(), stratum.end());
  return all;
}

// 64-bit FNV-1a of `text` (the same on every platform, unlike std::hash).
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;
  }
  return hash;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Point statistics
// ---------------------------------------------------------------------------------------------

double mean(std::span<const double> values) {
  require_values(values, "mean");
  double sum = 0.0;
  for (const double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double sample_std(std::span<const double> values) {
  require_values(values, "sample_std");
  if (values.size() == 1) return 0.0;
  const double m = mean(values);
  double squares = 0.0;
  for (const double v : values) squares += (v - m) * (v - m);
  return std::sqrt(squares / static_cast<double>(values.size() - 1));
}

double interquartile_mean(std::span<const double> values) {
  require_values(values, "interquartile_mean");
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const std::size_t cut = sorted.size() / 4;  // int(0.25 * n), as scipy.stats.trim_mean
  return mean(std::span<const double>(sorted).subspan(cut, sorted.size() - 2 * cut));
}

double percentile(std::vector<double> values, double q) {
  require_values(values, "percentile");
  if (!(q >= 0.0 && q <= 100.0)) {
    throw std::invalid_argument("percentile: q must lie in [0, 100], got " + std::to_string(q));
  }
  std::sort(values.begin(), values.end());
  const double h = static_cast<double>(values.size() - 1) * q / 100.0;
  const std::size_t below = static_cast<std::size_t>(std::floor(h));
  if (below + 1 >= values.size()) return values.back();
  const double fraction = h - static_cast<double>(below);
  return values[below] + fraction * (values[below + 1] - values[below]);
}

// ---------------------------------------------------------------------------------------------
// Stratified bootstrap
// ---------------------------------------------------------------------------------------------

std::vector<double> stratified_resample(const Strata& strata, rl::Random& random) {
  std::vector<double> resample;
  for (const std::vector<double>& stratum : strata) {
    const int n = static_cast<int>(stratum.size());
    for (int i = 0; i < n; ++i) resample.push_back(stratum[random.uniform_int(n)]);
  }
  return resample;
}

std::vector<double> bootstrap_distribution(const Strata& strata, const PooledStatistic& statistic,
                                           int resamples, rl::Random& random) {
  require_strata(strata);
  if (resamples < 1) {
    throw std::invalid_argument("bootstrap: resamples must be at least 1, got " +
                                std::to_string(resamples));
  }
  std::vector<double> statistics;
  statistics.reserve(static_cast<std::size_t>(resamples));
  for (int b = 0; b < resamples; ++b) {
    const std::vector<double> resample = stratified_resample(strata, random);
    statistics.push_back(statistic(resample));
  }
  return statistics;
}

ConfidenceInterval stratified_bootstrap_interval(const Strata& strata,
                                                 const PooledStatistic& statistic,
                                                 const BootstrapSettings& settings) {
  require_strata(strata);
  if (!(settings.confidence > 0.0 && settings.confidence < 1.0)) {
    throw std::invalid_argument("bootstrap: confidence must lie in (0, 1), got " +
                                std::to_string(settings.confidence));
  }
  rl::Random random(settings.seed);
  const std::vector<double> statistics =
      bootstrap_distribution(strata, statistic, settings.resamples, random);
  ConfidenceInterval interval;
  interval.point = statistic(pooled(strata));
  interval.low = percentile(statistics, 50.0 * (1.0 - settings.confidence));
  interval.high = percentile(statistics, 50.0 * (1.0 + settings.confidence));
  return interval;
}

// ---------------------------------------------------------------------------------------------
// Tidy per-x aggregation
// ---------------------------------------------------------------------------------------------

std::uint64_t point_seed(std::uint64_t seed, const std::string& task, const std::string& method,
                         std::int64_t x) {
  return rl::derived_seed(seed, fnv1a(task + "\n" + method), static_cast<std::uint64_t>(x));
}

std::vector<AggregatePoint> aggregate_curves(const std::vector<SeedCurve>& curves,
                                             const AggregationSettings& settings) {
  // (task, method) -> x -> the values of the seeds that have a point at x, in curve order.
  std::map<std::pair<std::string, std::string>, std::map<std::int64_t, std::vector<double>>> groups;
  for (const SeedCurve& curve : curves) {
    if (curve.x.size() != curve.value.size()) {
      throw std::invalid_argument("aggregate_curves: " + curve.task + "/" + curve.method + ": " +
                                  std::to_string(curve.x.size()) + " x values but " +
                                  std::to_string(curve.value.size()) + " scores");
    }
    auto& group = groups[{curve.task, curve.method}];
    std::vector<std::int64_t> seen = curve.x;
    std::sort(seen.begin(), seen.end());
    if (std::adjacent_find(seen.begin(), seen.end()) != seen.end()) {
      throw std::invalid_argument("aggregate_curves: " + curve.task + "/" + curve.method +
                                  ": a curve repeats an x value");
    }
    for (std::size_t i = 0; i < curve.x.size(); ++i) group[curve.x[i]].push_back(curve.value[i]);
  }

  std::vector<AggregatePoint> points;
  for (const auto& [key, by_x] : groups) {
    for (const auto& [x, values] : by_x) {
      AggregatePoint point;
      point.task = key.first;
      point.method = key.second;
      point.x = x;
      point.n_seeds = static_cast<int>(values.size());
      if (settings.statistic == SeedStatistic::kMeanStd) {
        point.value = mean(values);
        const double spread = sample_std(values);
        point.low = point.value - spread;
        point.high = point.value + spread;
      } else {
        BootstrapSettings bootstrap = settings.bootstrap;
        bootstrap.seed = point_seed(settings.bootstrap.seed, key.first, key.second, x);
        const ConfidenceInterval interval =
            stratified_bootstrap_interval({values}, interquartile_mean, bootstrap);
        point.value = interval.point;
        point.low = interval.low;
        point.high = interval.high;
      }
      points.push_back(point);
    }
  }
  return points;
}

}  // namespace nsr::experiments
