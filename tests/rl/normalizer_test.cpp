// Tests of Normalizer against hand-computed statistics (the total count starts at 1), the std
// floor, clipping, the averaging of workers' local sums, checkpoints, and that the hot paths
// allocate nothing.

#include "rl/normalizer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "tests/rl/allocation_counter.h"

namespace nsr::rl {
namespace {

// A batch from columns given as rows of an initializer (each inner list is one sample).
Matrix columns(std::initializer_list<std::initializer_list<float>> samples) {
  const auto n = Eigen::Index(samples.size());
  const auto d = Eigen::Index(samples.begin()->size());
  Matrix m(d, n);
  Eigen::Index j = 0;
  for (const auto& sample : samples) {
    Eigen::Index i = 0;
    for (float x : sample) m(i++, j) = x;
    ++j;
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// Initial state
// ---------------------------------------------------------------------------------------------

TEST(Normalizer, StartsWithMeanZeroStdOneAndCountOne) {
  Normalizer normalizer(3);
  EXPECT_EQ(normalizer.size(), 3);
  EXPECT_EQ(normalizer.eps(), 0.01f);
  EXPECT_EQ(normalizer.clip(), 5.0f);
  EXPECT_TRUE(normalizer.mean().isZero());
  EXPECT_TRUE(normalizer.std().isOnes());
  EXPECT_EQ(normalizer.total_count(), 1.0);
  EXPECT_EQ(normalizer.local().count, 0.0);
  EXPECT_TRUE(normalizer.local().sum.isZero());
  EXPECT_TRUE(normalizer.local().sumsq.isZero());
}

TEST(Normalizer, RejectsBadSettings) {
  EXPECT_THROW(Normalizer(0), std::invalid_argument);
  EXPECT_THROW(Normalizer(2, 0.0f), std::invalid_argument);
  EXPECT_THROW(Normalizer(2, 0.01f, -1.0f), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Statistics, hand-computed
// ---------------------------------------------------------------------------------------------

TEST(Normalizer, OneUpdateCountsTheInitialOne) {
  Normalizer normalizer(2);
  normalizer.accumulate(columns({{1, 2}, {3, 4}}));
  EXPECT_EQ(normalizer.local().count, 2.0);
  EXPECT_DOUBLE_EQ(normalizer.local().sum(0), 4.0);
  EXPECT_DOUBLE_EQ(normalizer.local().sum(1), 6.0);
  EXPECT_DOUBLE_EQ(normalizer.local().sumsq(0), 10.0);
  EXPECT_DOUBLE_EQ(normalizer.local().sumsq(1), 20.0);
  // Nothing changes before the recompute.
  EXPECT_TRUE(normalizer.mean().isZero());

  normalizer.recompute_stats();
  // total_count = 1 + 2 = 3: mean = (4/3, 6/3); var = sumsq/3 - mean^2 = (10/3 - 16/9, 20/3 - 4).
  EXPECT_EQ(normalizer.total_count(), 3.0);
  EXPECT_FLOAT_EQ(normalizer.mean()(0), 4.0f / 3.0f);
  EXPECT_FLOAT_EQ(normalizer.mean()(1), 2.0f);
  EXPECT_FLOAT_EQ(normalizer.std()(0), float(std::sqrt(14.0 / 9.0)));
  EXPECT_FLOAT_EQ(normalizer.std()(1), float(std::sqrt(8.0 / 3.0)));
  // The locals are cleared.
  EXPECT_EQ(normalizer.local().count, 0.0);
  EXPECT_TRUE(normalizer.local().sum.isZero());
}

TEST(Normalizer, TwoUpdatesAccumulateTotals) {
  Normalizer normalizer(2);
  normalizer.accumulate(columns({{1, 2}, {3, 4}}));
  normalizer.recompute_stats();
  normalizer.accumulate(columns({{5, 0}}));
  normalizer.recompute_stats();
  // Totals: sum (9, 6), sumsq (35, 20), count 4.
  EXPECT_EQ(normalizer.total_count(), 4.0);
  EXPECT_DOUBLE_EQ(normalizer.total_sum()(0), 9.0);
  EXPECT_DOUBLE_EQ(normalizer.total_sumsq()(0), 35.0);
  EXPECT_FLOAT_EQ(normalizer.mean()(0), 2.25f);
  EXPECT_FLOAT_EQ(normalizer.mean()(1), 1.5f);
  EXPECT_FLOAT_EQ(normalizer.std()(0), float(std::sqrt(35.0 / 4 - 2.25 * 2.25)));
  EXPECT_FLOAT_EQ(normalizer.std()(1), float(std::sqrt(20.0 / 4 - 1.5 * 1.5)));
}

TEST(Normalizer, SingleConstantSampleIsShrunkByTheInitialCount) {
  // One sample of 3: with total_count starting at 1 the mean is 3/2 and the variance
  // 9/2 - 9/4 = 9/4, not mean 3 and variance 0.
  Normalizer normalizer(1);
  normalizer.accumulate(columns({{3}}));
  normalizer.recompute_stats();
  EXPECT_FLOAT_EQ(normalizer.mean()(0), 1.5f);
  EXPECT_FLOAT_EQ(normalizer.std()(0), 1.5f);
}

TEST(Normalizer, StdIsFlooredAtEps) {
  Normalizer normalizer(2);
  normalizer.accumulate(Matrix::Zero(2, 50));
  normalizer.recompute_stats();
  EXPECT_FLOAT_EQ(normalizer.std()(0), 0.01f);
  EXPECT_FLOAT_EQ(normalizer.std()(1), 0.01f);
  EXPECT_TRUE(normalizer.mean().isZero());
  // A value 1 away from the mean is 100 standard deviations: clipped to 5.
  Matrix out(2, 1);
  normalizer.normalize(columns({{1, -0.02f}}), out);
  EXPECT_FLOAT_EQ(out(0, 0), 5.0f);
  EXPECT_FLOAT_EQ(out(1, 0), -2.0f);
}

TEST(Normalizer, AddToTotalsEqualsRecomputeStats) {
  Normalizer a(2), b(2);
  const Matrix samples = columns({{0.5f, -1}, {2, 3}, {-4, 0.25f}});
  a.accumulate(samples);
  b.accumulate(samples);
  a.recompute_stats();
  b.add_to_totals(b.local());
  b.clear_local();
  EXPECT_TRUE(a.mean() == b.mean());
  EXPECT_TRUE(a.std() == b.std());
  EXPECT_EQ(a.total_count(), b.total_count());
}

// ---------------------------------------------------------------------------------------------
// Several workers
// ---------------------------------------------------------------------------------------------

TEST(Normalizer, AverageOfTwoWorkersIsTheElementwiseMean) {
  Normalizer worker_a(1), worker_b(1);
  worker_a.accumulate(columns({{1}, {3}}));       // sum 4, sumsq 10, count 2
  worker_b.accumulate(columns({{5}, {7}, {9}}));  // sum 21, sumsq 155, count 3
  const std::vector<const Normalizer::LocalStatistics*> workers{&worker_a.local(),
                                                                &worker_b.local()};
  const Normalizer::LocalStatistics averaged = Normalizer::average(workers);
  EXPECT_DOUBLE_EQ(averaged.sum(0), 12.5);
  EXPECT_DOUBLE_EQ(averaged.sumsq(0), 82.5);
  EXPECT_DOUBLE_EQ(averaged.count, 2.5);

  Normalizer shared(1);
  shared.add_to_totals(averaged);
  // total_count 3.5: mean 12.5 / 3.5; var 82.5 / 3.5 - mean^2.
  const double mean = 12.5 / 3.5;
  EXPECT_EQ(shared.total_count(), 3.5);
  EXPECT_FLOAT_EQ(shared.mean()(0), float(mean));
  EXPECT_FLOAT_EQ(shared.std()(0), float(std::sqrt(82.5 / 3.5 - mean * mean)));

  // A normaliser shared by both workers, divided by the worker count, gives the same.
  Normalizer emulated(1);
  emulated.accumulate(columns({{1}, {3}}));
  emulated.accumulate(columns({{5}, {7}, {9}}));
  emulated.recompute_stats(2);
  EXPECT_EQ(emulated.total_count(), 3.5);
  EXPECT_FLOAT_EQ(emulated.mean()(0), shared.mean()(0));
  EXPECT_FLOAT_EQ(emulated.std()(0), shared.std()(0));
}

TEST(Normalizer, AverageRejectsNoWorkersAndMixedSizes) {
  EXPECT_THROW(Normalizer::average({}), std::invalid_argument);
  Normalizer a(1), b(2);
  const std::vector<const Normalizer::LocalStatistics*> workers{&a.local(), &b.local()};
  EXPECT_THROW(Normalizer::average(workers), std::invalid_argument);
  EXPECT_THROW(a.recompute_stats(0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Normalising and clipping
// ---------------------------------------------------------------------------------------------

TEST(Normalizer, NormalizeIsTheClippedZScore) {
  Normalizer normalizer(2);
  normalizer.accumulate(columns({{1, 2}, {3, 4}}));
  normalizer.recompute_stats();
  const Matrix raw = columns({{2, 1}, {-100, 100}});
  Matrix out(2, 2);
  normalizer.normalize(raw, out);
  const Vector mean = normalizer.mean();
  const Vector deviation = normalizer.std();
  EXPECT_FLOAT_EQ(out(0, 0), (2.0f - mean(0)) / deviation(0));
  EXPECT_FLOAT_EQ(out(1, 0), (1.0f - mean(1)) / deviation(1));
  EXPECT_FLOAT_EQ(out(0, 1), -5.0f);
  EXPECT_FLOAT_EQ(out(1, 1), 5.0f);
}

TEST(Normalizer, NormalizeInPlaceAndIntoABlock) {
  Normalizer normalizer(2);
  normalizer.accumulate(columns({{1, 2}, {3, 4}}));
  normalizer.recompute_stats();
  const Matrix raw = columns({{2, 1}, {0, 3}, {1, 1}});
  Matrix expected(2, 3);
  normalizer.normalize(raw, expected);
  Matrix in_place = raw;
  normalizer.normalize(in_place, in_place);
  EXPECT_TRUE(in_place == expected);
  // Into the top rows of a network input [o_norm; g_norm].
  Matrix input = Matrix::Constant(5, 3, 7.0f);
  normalizer.normalize(raw, input.topRows(2));
  EXPECT_TRUE(input.topRows(2) == expected);
  EXPECT_TRUE(input.bottomRows(3).isConstant(7.0f));
}

TEST(Normalizer, ClipRawLimitsToTwoHundred) {
  Matrix x = columns({{300, -250, 5}, {199.5f, -200, 0}});
  Normalizer::clip_raw(x);
  EXPECT_EQ(x(0, 0), 200.0f);
  EXPECT_EQ(x(1, 0), -200.0f);
  EXPECT_EQ(x(2, 0), 5.0f);
  EXPECT_EQ(x(0, 1), 199.5f);
  EXPECT_EQ(x(1, 1), -200.0f);
  Normalizer::clip_raw(x, 1.0f);
  EXPECT_EQ(x(0, 0), 1.0f);
  EXPECT_EQ(x(1, 0), -1.0f);
}

TEST(Normalizer, RejectsWrongShapes) {
  Normalizer normalizer(3);
  EXPECT_THROW(normalizer.accumulate(Matrix::Zero(2, 4)), std::invalid_argument);
  Matrix out(3, 2);
  EXPECT_THROW(normalizer.normalize(Matrix::Zero(3, 3), out), std::invalid_argument);
  EXPECT_THROW(normalizer.normalize(Matrix::Zero(2, 2), out), std::invalid_argument);
  Normalizer::LocalStatistics wrong{Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), 1.0};
  EXPECT_THROW(normalizer.add_to_totals(wrong), std::invalid_argument);
}

TEST(Normalizer, HotPathsAllocateNothing) {
  Normalizer normalizer(25);
  Matrix samples = Matrix::Random(25, 50) * 300.0f;
  Matrix out(25, 50);
  Matrix input(28, 256);
  Matrix batch = Matrix::Random(25, 256);
  const long before = test_support::heap_allocations();
  Normalizer::clip_raw(samples);
  normalizer.accumulate(samples);
  normalizer.recompute_stats();
  normalizer.accumulate(samples);
  normalizer.add_to_totals(normalizer.local());
  normalizer.clear_local();
  normalizer.normalize(samples, out);
  normalizer.normalize(batch, input.topRows(25));
  EXPECT_EQ(test_support::heap_allocations() - before, 0);
  // The counting works: copying the local statistics allocates.
  const Normalizer::LocalStatistics copy = normalizer.local();
  EXPECT_GT(test_support::heap_allocations() - before, 0);
  EXPECT_EQ(copy.sum.size(), 25);
}

// ---------------------------------------------------------------------------------------------
// Checkpoints
// ---------------------------------------------------------------------------------------------

TEST(Normalizer, SaveAndLoadRestoreEverything) {
  Normalizer original(2);
  original.accumulate(columns({{1, 2}, {3, 4}}));
  original.recompute_stats();
  original.accumulate(columns({{0.5f, 8}}));  // pending locals are saved too
  std::stringstream stream;
  original.save(stream);

  Normalizer restored(2);
  restored.load(stream);
  EXPECT_TRUE(restored.mean() == original.mean());
  EXPECT_TRUE(restored.std() == original.std());
  EXPECT_EQ(restored.total_count(), original.total_count());
  EXPECT_TRUE(restored.total_sum() == original.total_sum());
  EXPECT_TRUE(restored.total_sumsq() == original.total_sumsq());
  EXPECT_EQ(restored.local().count, original.local().count);
  EXPECT_TRUE(restored.local().sum == original.local().sum);
  // Both continue identically.
  original.recompute_stats();
  restored.recompute_stats();
  EXPECT_TRUE(restored.mean() == original.mean());
  EXPECT_TRUE(restored.std() == original.std());
}

TEST(Normalizer, LoadRejectsOtherSizesAndTruncatedRecords) {
  Normalizer original(2);
  original.accumulate(columns({{1, 2}}));
  original.recompute_stats();
  std::stringstream stream;
  original.save(stream);
  const std::string record = stream.str();

  Normalizer other_size(3);
  std::istringstream in_size(record);
  try {
    other_size.load(in_size);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("size 2"), std::string::npos) << e.what();
  }

  Normalizer other_eps(2, 0.1f);
  std::istringstream in_eps(record);
  EXPECT_THROW(other_eps.load(in_eps), std::runtime_error);

  Normalizer truncated(2);
  std::istringstream in_short(record.substr(0, record.size() - 3));
  EXPECT_THROW(truncated.load(in_short), std::runtime_error);
  EXPECT_TRUE(truncated.mean().isZero());  // unchanged
  EXPECT_EQ(truncated.total_count(), 1.0);

  std::istringstream garbage("not a normalizer at all, just text");
  EXPECT_THROW(truncated.load(garbage), std::runtime_error);
}

}  // namespace
}  // namespace nsr::rl
