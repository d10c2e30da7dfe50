// Tests of experiments/statistics: mean, sample std and IQM against hand-computed values, the
// numpy-style percentile, the stratified bootstrap (degenerate tables, determinism, tables
// whose resamples can be enumerated by hand, strata that never mix) and the per-x aggregation.

#include "experiments/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <span>
#include <stdexcept>
#include <vector>

#include "rl/random.h"

namespace nsr::experiments {
namespace {

// ---------------------------------------------------------------------------------------------
// Point statistics
// ---------------------------------------------------------------------------------------------

// 8 values: a multiple of 4, so the IQM is the mean of exactly the middle half.
TEST(StatisticsTest, EightValuesMeanStdIqm) {
  const std::vector<double> values{5, 2, 9, 4, 7, 4, 5, 4};
  // mean = (5 + 2 + 9 + 4 + 7 + 4 + 5 + 4) / 8 = 40 / 8 = 5.
  EXPECT_DOUBLE_EQ(mean(values), 5.0);
  // Squared deviations from 5: 0, 9, 16, 1, 4, 1, 0, 1; sum 32; sample variance 32 / (8 - 1).
  EXPECT_DOUBLE_EQ(sample_std(values), std::sqrt(32.0 / 7.0));
  EXPECT_NEAR(sample_std(values), 2.1380899353, 1e-10);
  // Sorted: 2 4 | 4 4 5 5 | 7 9; floor(8 / 4) = 2 cut from each end; (4 + 4 + 5 + 5) / 4 = 4.5.
  EXPECT_DOUBLE_EQ(interquartile_mean(values), 4.5);
}

// 10 values: not a multiple of 4. Our IQM (rliable = scipy.stats.trim_mean(x, 0.25)) cuts
// int(0.25 * 10) = 2 values from each end and averages the 6 left, with no fractional weights.
TEST(StatisticsTest, TenValuesIqmCutsFloorOfAQuarter) {
  const std::vector<double> values{6, 0, 11, 3, 10, 1, 5, 12, 2, 4};
  // mean = (0 + 1 + 2 + 3 + 4 + 5 + 6 + 10 + 11 + 12) / 10 = 54 / 10 = 5.4.
  EXPECT_DOUBLE_EQ(mean(values), 5.4);
  // Sum of squares 0+1+4+9+16+25+36+100+121+144 = 456; sum of squared deviations
  // 456 - 54^2 / 10 = 456 - 291.6 = 164.4; sample variance 164.4 / 9 = 18.2666...
  EXPECT_NEAR(sample_std(values), std::sqrt(164.4 / 9.0), 1e-12);
  EXPECT_NEAR(sample_std(values), 4.2739521132, 1e-10);
  // Sorted: 0 1 | 2 3 4 5 6 10 | 11 12; (2 + 3 + 4 + 5 + 6 + 10) / 6 = 30 / 6 = 5.
  // (A fractionally weighted middle 50 %, cutting 2.5 from each end, would give
  // (0.5*2 + 3 + 4 + 5 + 6 + 0.5*10) / 5 = 24 / 5 = 4.8: that is NOT our definition.)
  EXPECT_DOUBLE_EQ(interquartile_mean(values), 5.0);
}

// Fewer than 4 values cut nothing: the IQM is the mean (as scipy.stats.trim_mean).
TEST(StatisticsTest, IqmOfFewValuesIsTheMean) {
  const std::vector<double> three{0.2, 0.9, 0.4};
  EXPECT_DOUBLE_EQ(interquartile_mean(three), mean(three));
  // 5 values: floor(5 / 4) = 1 cut from each end of 1 2 3 4 100; (2 + 3 + 4) / 3 = 3.
  EXPECT_DOUBLE_EQ(interquartile_mean(std::vector<double>{100, 3, 1, 4, 2}), 3.0);
}

// One value: it is the mean and IQM, and its spread is 0 (not NaN).
TEST(StatisticsTest, SingleValue) {
  const std::vector<double> one{0.7};
  EXPECT_DOUBLE_EQ(mean(one), 0.7);
  EXPECT_DOUBLE_EQ(interquartile_mean(one), 0.7);
  EXPECT_DOUBLE_EQ(sample_std(one), 0.0);
}

// Empty inputs are errors.
TEST(StatisticsTest, EmptyInputsThrow) {
  const std::vector<double> none;
  EXPECT_THROW(mean(none), std::invalid_argument);
  EXPECT_THROW(sample_std(none), std::invalid_argument);
  EXPECT_THROW(interquartile_mean(none), std::invalid_argument);
  EXPECT_THROW(percentile(none, 50), std::invalid_argument);
}

// numpy.percentile's linear interpolation: h = (n - 1) q / 100 between sorted neighbours.
TEST(StatisticsTest, PercentileIsNumpyLinear) {
  const std::vector<double> values{4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(percentile(values, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(values, 25), 1.75);  // h = 3 * 0.25 = 0.75: 1 + 0.75 * (2 - 1)
  EXPECT_DOUBLE_EQ(percentile(values, 50), 2.5);   // h = 1.5
  EXPECT_DOUBLE_EQ(percentile(values, 100), 4.0);
  EXPECT_DOUBLE_EQ(percentile({7}, 2.5), 7.0);
  EXPECT_THROW(percentile(values, 101), std::invalid_argument);
  EXPECT_THROW(percentile(values, -1), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Stratified bootstrap
// ---------------------------------------------------------------------------------------------

// The pooled mean as a bootstrap statistic.
double pooled_mean(std::span<const double> values) { return mean(values); }

// All seeds equal: every resample is the same table, so the interval has zero width.
TEST(BootstrapTest, DegenerateTableGivesZeroWidthInterval) {
  const Strata strata{{0.5, 0.5, 0.5, 0.5, 0.5}};
  for (const PooledStatistic& statistic :
       {PooledStatistic(pooled_mean), PooledStatistic(interquartile_mean)}) {
    const ConfidenceInterval interval = stratified_bootstrap_interval(strata, statistic, {});
    EXPECT_DOUBLE_EQ(interval.point, 0.5);
    EXPECT_DOUBLE_EQ(interval.low, 0.5);
    EXPECT_DOUBLE_EQ(interval.high, 0.5);
  }
}

// With a fixed seed the interval is the same every time and contains the point estimate; the
// seed does change the resamples.
TEST(BootstrapTest, FixedSeedIsDeterministicAndContainsThePoint) {
  const Strata strata{{0.1, 0.4, 0.35, 0.8, 0.6, 0.55, 0.9, 0.2}};
  BootstrapSettings settings;
  settings.seed = 17;
  const ConfidenceInterval first =
      stratified_bootstrap_interval(strata, interquartile_mean, settings);
  const ConfidenceInterval second =
      stratified_bootstrap_interval(strata, interquartile_mean, settings);
  EXPECT_EQ(first.point, second.point);
  EXPECT_EQ(first.low, second.low);
  EXPECT_EQ(first.high, second.high);
  // Sorted 0.1 0.2 | 0.35 0.4 0.55 0.6 | 0.8 0.9: IQM = 1.9 / 4 = 0.475.
  EXPECT_DOUBLE_EQ(first.point, 0.475);
  EXPECT_LE(first.low, first.point);
  EXPECT_GE(first.high, first.point);
  EXPECT_LT(first.low, first.high);
  EXPECT_GE(first.low, 0.1);
  EXPECT_LE(first.high, 0.9);

  rl::Random first_stream(17);
  rl::Random second_stream(17);
  rl::Random other_stream(18);
  const std::vector<double> first_draws =
      bootstrap_distribution(strata, interquartile_mean, 50, first_stream);
  const std::vector<double> second_draws =
      bootstrap_distribution(strata, interquartile_mean, 50, second_stream);
  const std::vector<double> other_draws =
      bootstrap_distribution(strata, interquartile_mean, 50, other_stream);
  EXPECT_EQ(first_draws, second_draws);
  EXPECT_NE(first_draws, other_draws);
}

// Two seeds a = 0.25, b = 0.75: the resamples are {a,a}, {a,b}, {b,a}, {b,b}, each with
// probability 1/4, so the resampled mean is 0.25 (1/4), 0.5 (1/2) or 0.75 (1/4). The 2.5 %
// and 97.5 % points fall inside the extreme blocks ({a,a} and {b,b} each hold about 500 of the
// 2000 sorted resamples, far more than the 50 below index h = 1999 * 0.025 = 49.975), so the
// interval is exactly [a, b].
TEST(BootstrapTest, TwoSeedsMatchTheEnumeratedResamples) {
  const Strata strata{{0.25, 0.75}};
  rl::Random random(3);
  const std::vector<double> distribution =
      bootstrap_distribution(strata, pooled_mean, 2000, random);
  std::map<double, int> counts;
  for (const double value : distribution) ++counts[value];
  ASSERT_EQ(counts.size(), 3u);  // exactly the enumerated values
  EXPECT_EQ(counts.count(0.25), 1u);
  EXPECT_EQ(counts.count(0.5), 1u);
  EXPECT_EQ(counts.count(0.75), 1u);
  EXPECT_NEAR(counts[0.25], 500, 100);  // binomial sd sqrt(2000 * 1/4 * 3/4) = 19.4
  EXPECT_NEAR(counts[0.5], 1000, 100);
  EXPECT_NEAR(counts[0.75], 500, 100);

  BootstrapSettings settings;
  settings.seed = 3;
  const ConfidenceInterval interval = stratified_bootstrap_interval(strata, pooled_mean, settings);
  EXPECT_DOUBLE_EQ(interval.point, 0.5);
  EXPECT_DOUBLE_EQ(interval.low, 0.25);
  EXPECT_DOUBLE_EQ(interval.high, 0.75);
}

// Four seeds 0, 0, 0, 1: a resample's mean is k / 4 with k ~ Binomial(4, 1/4) ones drawn:
// P(k) = 81, 108, 54, 12, 1 (/256) for k = 0..4. The 2.5 % point is 0 (P(k = 0) = 31.6 %).
// The 97.5 % point is 0.75: P(k >= 3) = 13/256 = 5.1 % > 2.5 % but P(k = 4) = 1/256 = 0.4 %
// < 2.5 % (with B = 2000, h = 1999 * 0.975 = 1949.025 lands among the ~102 resamples with
// k >= 3 but above the ~8 with k = 4).
TEST(BootstrapTest, FourSeedsUpperBoundIsAnInteriorLevel) {
  const Strata strata{{0, 0, 1, 0}};
  BootstrapSettings settings;
  settings.seed = 11;
  const ConfidenceInterval interval = stratified_bootstrap_interval(strata, pooled_mean, settings);
  EXPECT_DOUBLE_EQ(interval.point, 0.25);
  EXPECT_DOUBLE_EQ(interval.low, 0.0);
  EXPECT_DOUBLE_EQ(interval.high, 0.75);
}

// Every value of a resampled stratum comes from that stratum, and each stratum keeps its size
// and position in the pooled resample.
TEST(BootstrapTest, ResamplingNeverMixesStrata) {
  const Strata strata{{0.1, 0.2, 0.3}, {10.5, 11.5}, {-7.0}};
  rl::Random random(5);
  int mixed = 0;
  const auto check = [&](std::span<const double> pooled) {
    if (pooled.size() != 6) return ++mixed, 0.0;
    for (int i = 0; i < 3; ++i)
      mixed += std::count(strata[0].begin(), strata[0].end(), pooled[i]) == 0;
    for (int i = 3; i < 5; ++i)
      mixed += std::count(strata[1].begin(), strata[1].end(), pooled[i]) == 0;
    mixed += pooled[5] != -7.0;
    return 0.0;
  };
  bootstrap_distribution(strata, check, 2000, random);
  EXPECT_EQ(mixed, 0);
}

// Tasks at 0 and at 1: without strata the pooled mean would vary from resample to resample;
// stratified, every resample holds two values of each task, so the mean is always 0.5.
TEST(BootstrapTest, StratifiedPooledMeanOfConstantTasksIsExact) {
  const Strata strata{{0.0, 0.0}, {1.0, 1.0}};
  const ConfidenceInterval interval = stratified_bootstrap_interval(strata, pooled_mean, {});
  EXPECT_DOUBLE_EQ(interval.point, 0.5);
  EXPECT_DOUBLE_EQ(interval.low, 0.5);
  EXPECT_DOUBLE_EQ(interval.high, 0.5);
}

// Bad strata or settings are errors.
TEST(BootstrapTest, BadInputsThrow) {
  BootstrapSettings settings;
  EXPECT_THROW(stratified_bootstrap_interval({}, pooled_mean, settings), std::invalid_argument);
  EXPECT_THROW(stratified_bootstrap_interval({{1.0}, {}}, pooled_mean, settings),
               std::invalid_argument);
  settings.resamples = 0;
  EXPECT_THROW(stratified_bootstrap_interval({{1.0}}, pooled_mean, settings),
               std::invalid_argument);
  settings.resamples = 10;
  settings.confidence = 1.0;
  EXPECT_THROW(stratified_bootstrap_interval({{1.0}}, pooled_mean, settings),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Per-x aggregation
// ---------------------------------------------------------------------------------------------

// Mean -/+ std per (task, method, x) over the seeds that have x, sorted by task, method, x.
TEST(AggregationTest, MeanStdOverTheSeedsThatHaveEachX) {
  const std::vector<SeedCurve> curves{
      {"FetchPush", "nsr", {1, 2, 3}, {0.2, 0.4, 0.9}},
      {"FetchPush", "nsr", {1, 2}, {0.4, 0.8}},
      {"FetchPush", "none", {2}, {0.3}},
      {"FetchPick", "nsr", {1}, {0.1}},
  };
  const std::vector<AggregatePoint> points = aggregate_curves(curves, {});
  ASSERT_EQ(points.size(), 5u);
  // FetchPick < FetchPush; none < nsr.
  EXPECT_EQ(points[0].task, "FetchPick");
  EXPECT_EQ(points[1].method, "none");
  EXPECT_EQ(points[1].n_seeds, 1);
  EXPECT_DOUBLE_EQ(points[1].low, 0.3);  // one seed: zero-width band
  // nsr x = 1: {0.2, 0.4}: mean 0.3, std sqrt((0.1^2 + 0.1^2) / 1) = sqrt(0.02).
  EXPECT_EQ(points[2].x, 1);
  EXPECT_EQ(points[2].n_seeds, 2);
  EXPECT_NEAR(points[2].value, 0.3, 1e-15);
  EXPECT_NEAR(points[2].high - points[2].value, std::sqrt(0.02), 1e-15);
  EXPECT_NEAR(points[2].value - points[2].low, std::sqrt(0.02), 1e-15);
  // nsr x = 2: {0.4, 0.8}: mean 0.6; x = 3: only the first seed.
  EXPECT_NEAR(points[3].value, 0.6, 1e-15);
  EXPECT_EQ(points[4].x, 3);
  EXPECT_EQ(points[4].n_seeds, 1);
  EXPECT_DOUBLE_EQ(points[4].value, 0.9);
}

// IQM with a bootstrap CI per point, seeded per point: the same numbers every time, and a
// group's numbers do not depend on the other groups.
TEST(AggregationTest, IqmBootstrapIsSeededPerPoint) {
  AggregationSettings settings;
  settings.statistic = SeedStatistic::kIqmBootstrap;
  settings.bootstrap.resamples = 500;
  settings.bootstrap.seed = 4;
  const SeedCurve a{"FetchPush", "nsr", {5}, {0.2}};
  const SeedCurve b{"FetchPush", "nsr", {5}, {0.6}};
  const SeedCurve c{"FetchPush", "nsr", {5}, {0.7}};
  const SeedCurve d{"FetchPush", "nsr", {5}, {0.9}};
  const SeedCurve other{"FetchSlide", "none", {5}, {0.0}};
  const std::vector<AggregatePoint> alone = aggregate_curves({a, b, c, d}, settings);
  const std::vector<AggregatePoint> with_other = aggregate_curves({other, a, b, c, d}, settings);
  ASSERT_EQ(alone.size(), 1u);
  ASSERT_EQ(with_other.size(), 2u);
  // Sorted 0.2 | 0.6 0.7 | 0.9: IQM = 0.65.
  EXPECT_DOUBLE_EQ(alone[0].value, 0.65);
  EXPECT_EQ(alone[0].n_seeds, 4);
  EXPECT_EQ(alone[0].low, with_other[0].low);
  EXPECT_EQ(alone[0].high, with_other[0].high);
  const ConfidenceInterval direct =
      stratified_bootstrap_interval({{0.2, 0.6, 0.7, 0.9}}, interquartile_mean,
                                    {500, point_seed(4, "FetchPush", "nsr", 5), 0.95});
  EXPECT_EQ(alone[0].low, direct.low);
  EXPECT_EQ(alone[0].high, direct.high);
  EXPECT_LE(alone[0].low, alone[0].value);
  EXPECT_GE(alone[0].high, alone[0].value);
}

// Curves whose x and values differ in length, or that repeat an x, are errors.
TEST(AggregationTest, MalformedCurvesThrow) {
  EXPECT_THROW(aggregate_curves({{"T", "m", {1, 2}, {0.5}}}, {}), std::invalid_argument);
  EXPECT_THROW(aggregate_curves({{"T", "m", {1, 1}, {0.5, 0.6}}}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace nsr::experiments
