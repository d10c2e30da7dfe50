// Tests of experiments/comparison_table: the campaign's tables computed from run folders written
// by hand, whose IQMs, intervals, milestones and wall-clock times are known: the epochs shown,
// the reference and whether it lies inside the interval, the curve summary (wall-clock, CPU,
// commit, first epochs at 0.5 and 0.9), the markdown rows, and that an edited progress.csv
// changes the tables (nothing is cached).

#include "experiments/comparison_table.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "experiments/run_results.h"
#include "tests/experiments/scratch_folder.h"
#include "tests/experiments/written_run_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;

// A step curve over 20 epochs: 0 before `half`, 0.5 from epoch `half`, 1 from epoch `full`.
std::vector<double> step_curve(int half, int full) {
  std::vector<double> success;
  for (int epoch = 1; epoch <= 20; ++epoch)
    success.push_back(epoch >= full ? 1.0 : epoch >= half ? 0.5 : 0.0);
  return success;
}

// The row of `epoch` of (task, curve), or nullptr.
const EpochComparison* row_at(const FigureComparison& comparison, const std::string& curve,
                              std::int64_t epoch) {
  for (const EpochComparison& row : comparison.epochs)
    if (row.curve == curve && row.epoch == epoch) return &row;
  return nullptr;
}

// Three DDPG-HER seeds and one NSR seed of FetchPush, 20 epochs of 2 cycles each.
class ComparisonTableTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = test_support::fresh_test_folder("nsr_comparison_table_test");
    ExperimentConfig config;
    config.task = "FetchPush";
    config.method = "none";
    config.label = "DDPG-HER";
    config.name = "push_ddpg_her";
    config.cycles_per_epoch = 2;
    // seed s: 0.5 from epoch 8 + 2s, 1 from 15 + s; 10 (s + 1) seconds per cycle.
    for (int seed = 0; seed < 3; ++seed) {
      config.seed = std::uint64_t(seed);
      test_support::WrittenRun run{config, step_curve(8 + 2 * seed, 15 + seed)};
      run.seconds_per_cycle = 10.0 * (seed + 1);
      write(run, "push_ddpg_her/seed" + std::to_string(seed));
    }
    config.label = "NSR";
    config.method = "nsr";
    config.name = "push_nsr";
    config.seed = 0;
    test_support::WrittenRun nsr{config, step_curve(5, 30)};  // never reaches 1
    nsr.cpu = "Other CPU";
    nsr.commit = "fedcba9876543210";
    write(nsr, "push_nsr/seed0");
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Writes `run` into the scratch folder at `relative` and remembers it.
  void write(const test_support::WrittenRun& run, const std::string& relative) {
    test_support::write_run_folder(folder_ / relative, run);
    runs_.push_back(folder_ / relative);
  }
  // The tables of the runs against `reference`.
  FigureComparison compare(PublishedSource reference) const {
    return compare_figure(runs_, reference, BootstrapSettings{});
  }

  fs::path folder_;             // the scratch folder
  std::vector<fs::path> runs_;  // the run folders written
};

TEST_F(ComparisonTableTest, EpochRowsHoldTheIqmIntervalAndReference) {
  const FigureComparison comparison = compare(PublishedSource::kTianhongDai);
  // DDPG-HER: kTableEpochs that exist (10, 20), TianhongDai's Push epochs (7, 12, 20), the last.
  std::vector<std::int64_t> epochs;
  for (const EpochComparison& row : comparison.epochs)
    if (row.curve == "DDPG-HER") epochs.push_back(row.epoch);
  EXPECT_EQ(epochs, (std::vector<std::int64_t>{7, 10, 12, 20}));

  const EpochComparison* seven = row_at(comparison, "DDPG-HER", 7);  // 0, 0, 0 vs 0.10
  ASSERT_TRUE(seven);
  EXPECT_EQ(seven->n_seeds, 3);
  EXPECT_DOUBLE_EQ(seven->iqm, 0.0);
  EXPECT_DOUBLE_EQ(seven->high, 0.0);
  ASSERT_TRUE(seven->reference);
  EXPECT_DOUBLE_EQ(seven->reference->low, 0.10);
  EXPECT_EQ(seven->inside, false);
  const EpochComparison* ten = row_at(comparison, "DDPG-HER", 10);  // 0.5, 0.5, 0: no reference
  ASSERT_TRUE(ten);
  EXPECT_NEAR(ten->iqm, 1.0 / 3.0, 1e-12);  // three seeds: the IQM is the mean
  EXPECT_LE(ten->low, ten->iqm);
  EXPECT_GE(ten->high, ten->iqm);
  EXPECT_GE(ten->low, 0.0);
  EXPECT_LE(ten->high, 0.5);
  EXPECT_FALSE(ten->reference);
  EXPECT_FALSE(ten->inside);
  const EpochComparison* twelve = row_at(comparison, "DDPG-HER", 12);  // 0.5 x 3 vs 0.50
  ASSERT_TRUE(twelve);
  EXPECT_DOUBLE_EQ(twelve->low, 0.5);
  EXPECT_DOUBLE_EQ(twelve->high, 0.5);
  EXPECT_EQ(twelve->inside, true);
  const EpochComparison* twenty = row_at(comparison, "DDPG-HER", 20);  // 1 x 3 vs 0.97
  ASSERT_TRUE(twenty);
  EXPECT_DOUBLE_EQ(twenty->iqm, 1.0);
  EXPECT_EQ(twenty->inside, false);

  // The same numbers as `nsr plot --stat iqm --x epochs` (statistics.h's aggregation).
  std::vector<SeedCurve> curves;
  for (const fs::path& folder : runs_) {
    const RunResults run = read_run_results(folder);
    SeedCurve curve{run.task, run.method, {}, {}};
    learning_curve(run, XAxis::kEpochs, curve.x, curve.value);
    curves.push_back(curve);
  }
  AggregationSettings settings;
  settings.statistic = SeedStatistic::kIqmBootstrap;
  for (const AggregatePoint& point : aggregate_curves(curves, settings)) {
    if (point.method != "DDPG-HER" || point.x != 10) continue;
    EXPECT_DOUBLE_EQ(ten->low, point.low);
    EXPECT_DOUBLE_EQ(ten->high, point.high);
  }

  // NSR has no TianhongDai curve; with the NSR repository's it does.
  EXPECT_FALSE(row_at(comparison, "NSR", 20)->reference);
  const FigureComparison against_nsr = compare(PublishedSource::kNsr);
  const EpochComparison* nsr_twenty = row_at(against_nsr, "NSR", 20);  // 0.5 vs 0.05-0.14
  ASSERT_TRUE(nsr_twenty && nsr_twenty->reference);
  EXPECT_DOUBLE_EQ(nsr_twenty->reference->high, 0.14);
  EXPECT_EQ(nsr_twenty->inside, false);
  EXPECT_FALSE(row_at(against_nsr, "DDPG-HER", 7));  // not an epoch of the NSR curves
  for (const EpochComparison& row : compare(PublishedSource::kNone).epochs)
    EXPECT_FALSE(row.reference);
}

TEST_F(ComparisonTableTest, CurveSummaryHasWallClockMachineAndMilestones) {
  const FigureComparison comparison = compare(PublishedSource::kTianhongDai);
  ASSERT_EQ(comparison.curves.size(), 2u);
  const CurveSummary& ddpg = comparison.curves[0];  // sorted: DDPG-HER, NSR
  EXPECT_EQ(ddpg.curve, "DDPG-HER");
  EXPECT_EQ(ddpg.runs, 3);
  // Final times: 40 cycles x 10, 20, 30 s.
  EXPECT_DOUBLE_EQ(ddpg.time_mean_s.value_or(-1), 800.0);
  EXPECT_DOUBLE_EQ(ddpg.time_min_s, 400.0);
  EXPECT_DOUBLE_EQ(ddpg.time_max_s, 1200.0);
  EXPECT_EQ(ddpg.last_epoch, 20);
  // IQM 0.5 first at epoch 12 (0.5, 0.5, 0.5): 24 cycles x 10, 20, 30 s -> IQM 480 s.
  ASSERT_TRUE(ddpg.half);
  EXPECT_EQ(ddpg.half->epoch, 12);
  EXPECT_DOUBLE_EQ(ddpg.half->wall_clock_s, 480.0);
  // IQM 0.9 first at epoch 17 (1, 1, 1; at 16 it is 5/6): 34 cycles -> 680 s.
  ASSERT_TRUE(ddpg.ninety);
  EXPECT_EQ(ddpg.ninety->epoch, 17);
  EXPECT_DOUBLE_EQ(ddpg.ninety->wall_clock_s, 680.0);
  EXPECT_EQ(ddpg.cpus, (std::vector<std::string>{"Test CPU 9000 (2 CPUs)"}));
  EXPECT_EQ(ddpg.commits, (std::vector<std::string>{"0123456789"}));
  const CurveSummary& nsr = comparison.curves[1];
  EXPECT_EQ(nsr.half->epoch, 5);
  EXPECT_FALSE(nsr.ninety);

  const std::string markdown =
      figure_markdown(CampaignFigure{"push_check", "paper", PublishedSource::kTianhongDai},
                      comparison, "push_check/push_check.png", "Collected: 4 runs.");
  EXPECT_EQ(markdown.rfind("### push_check\n\nCollected: 4 runs. Profile `paper`; reference: "
                           "TianhongDai's",
                           0),
            0u)
      << markdown;
  for (const std::string line :
       {"![push_check](push_check/push_check.png)",
        "Plot: [PNG](push_check/push_check.png), [SVG](push_check/push_check.svg)",
        "| FetchPush | DDPG-HER | 3 | 13 min (6.7 min – 20 min) | epoch 12 (8.0 min) | epoch 17 "
        "(11 min) | Test CPU 9000 (2 CPUs) | 0123456789 |",
        "| FetchPush | NSR | 1 | 6.7 min | epoch 5 (100.0 s) | not reached (by epoch 20) | Other "
        "CPU (2 CPUs) | fedcba9876 |",
        "| FetchPush | DDPG-HER | 7 | 3 | 0.00 | [0.00, 0.00] | 0.10 | no |",
        "| FetchPush | DDPG-HER | 12 | 3 | 0.50 | [0.50, 0.50] | 0.50 | yes |",
        "| FetchPush | NSR | 20 | 1 | 0.50 | [0.50, 0.50] | – | – |"})
    EXPECT_NE(markdown.find(line), std::string::npos) << line << "\n" << markdown;

  const std::string headline = push_headline_markdown(
      {CampaignFigure{"push_check", "paper", PublishedSource::kTianhongDai}}, {comparison});
  EXPECT_NE(headline.find("| push_check | DDPG-HER | 3 | epoch 17 (11 min) | epoch 12 (8.0 min) |"),
            std::string::npos)
      << headline;
  EXPECT_EQ(push_headline_markdown({}, {}), "");
  EXPECT_NE(
      figure_markdown(CampaignFigure{"empty", "paper", PublishedSource::kNsr}, {}, "e.png", "")
          .find("No finished run collected yet."),
      std::string::npos);
}

TEST_F(ComparisonTableTest, AnEditedProgressCsvChangesTheTables) {
  const EpochComparison before = *row_at(compare(PublishedSource::kTianhongDai), "DDPG-HER", 7);
  EXPECT_DOUBLE_EQ(before.iqm, 0.0);
  // Seed 2 now succeeds from the start.
  ExperimentConfig config = load_experiment_config((runs_[2] / "config.yaml").string());
  test_support::write_run_folder(runs_[2], test_support::WrittenRun{config, step_curve(1, 1)});
  const FigureComparison after = compare(PublishedSource::kTianhongDai);
  EXPECT_NEAR(row_at(after, "DDPG-HER", 7)->iqm, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(after.curves[0].half->epoch, 8);  // 0.5, 0, 1

  // A malformed file is named with its line.
  std::ofstream(runs_[1] / "progress.csv", std::ios::app) << "1,2,3\n";
  try {
    compare(PublishedSource::kNone);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind((runs_[1] / "progress.csv").string() + ":42: ", 0), 0u)
        << e.what();
  }
}

TEST(DurationTextTest, SecondsMinutesHours) {
  EXPECT_EQ(duration_text(42.0), "42.0 s");
  EXPECT_EQ(duration_text(3420.0), "57 min");
  EXPECT_EQ(duration_text(3.2 * 3600.0), "3.2 h");
}

}  // namespace
}  // namespace nsr::experiments
