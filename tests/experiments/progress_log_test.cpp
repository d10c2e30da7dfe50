// Tests of the run folder's progress.csv: header and row format, resume (rows of later cycles
// and a partial last line dropped), header and row errors naming the file, and read().

#include "experiments/progress_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "tests/experiments/scratch_folder.h"

namespace nsr::experiments {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// The header line, the columns that experiments/README.md lists for progress.csv.
constexpr char kHeader[] =
    "epoch,cycle,env_steps,episodes,updates,success_rate,actor_loss,critic_loss,rnd_loss,"
    "weight_mean,weight_max,time_total_s,time_env_s,time_update_s";

// The whole content of `path`.
std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Replaces `path` by `text`.
void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// A report of global cycle `cycle` (cycles_per_epoch 2) with distinct, exactly printable values.
rl::CycleReport report_of(int cycle, bool evaluated = false) {
  rl::CycleReport report;
  report.epoch = cycle / 2;
  report.cycle = cycle % 2;
  report.end_of_epoch = cycle % 2 == 1;
  report.env_steps = 100 * (cycle + 1);
  report.episodes = 2 * (cycle + 1);
  report.updates = 40 * (cycle + 1);
  report.evaluated = evaluated;
  report.success_rate = evaluated ? 0.25 * cycle : 0.0;
  report.actor_loss = -0.5 - cycle;
  report.critic_loss = 0.125 * cycle;
  report.rnd_loss = 0.001;
  report.weight_mean = 1.5;
  report.weight_max = 3.0;
  report.time_total_s = 10.5 * (cycle + 1);
  report.time_env_s = 4.25 * (cycle + 1);
  report.time_update_s = 6.0 * (cycle + 1);
  return report;
}

// The message of the std::runtime_error that `action` throws.
template <typename Action>
std::string runtime_error_of(Action action) {
  try {
    action();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error";
  return {};
}

// A fresh folder per test, removed afterwards.
class ProgressLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = nsr::test_support::fresh_test_folder("progress_log_test");
    path_ = folder_ / "progress.csv";
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // Writes a new log with the rows of global cycles 0 .. count - 1 (cycle 1 evaluated).
  void write_rows(int count) {
    ProgressLog log(path_, 0);
    for (int cycle = 0; cycle < count; ++cycle) log.append(report_of(cycle, cycle == 1), cycle);
  }

  std::filesystem::path folder_;  // of this test
  std::filesystem::path path_;    // progress.csv in it
};

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

TEST_F(ProgressLogTest, HeaderIsTheSpecifiedColumns) {
  EXPECT_EQ(ProgressLog::header(), kHeader);
  ASSERT_EQ(ProgressLog::columns().size(), 14u);
  EXPECT_EQ(ProgressLog::columns().front(), "epoch");
  EXPECT_EQ(ProgressLog::columns().back(), "time_update_s");
}

TEST_F(ProgressLogTest, NewLogWritesHeaderAndOneFlushedLinePerAppend) {
  ProgressLog log(path_, 0);
  EXPECT_EQ(file_text(path_), std::string(kHeader) + "\n");
  log.append(report_of(0), 0);
  // Flushed at once: visible to another reader while the log is open.
  EXPECT_EQ(file_text(path_),
            std::string(kHeader) + "\n0,0,100,2,40,,-0.5,0,0.001,1.5,3,10.500,4.250,6.000\n");
  log.append(report_of(1, true), 1);
  EXPECT_EQ(file_text(path_), std::string(kHeader) +
                                  "\n0,0,100,2,40,,-0.5,0,0.001,1.5,3,10.500,4.250,6.000\n"
                                  "0,1,200,4,80,0.25,-1.5,0.125,0.001,1.5,3,21.000,8.500,12.000\n");
  EXPECT_EQ(log.rows(), 2);
}

TEST_F(ProgressLogTest, NumbersKeepUsefulDigits) {
  rl::CycleReport report;
  report.epoch = 3;
  report.env_steps = 123456789012;  // exact integers, however large
  report.episodes = 2469135780;
  report.updates = 987654321;
  report.evaluated = true;
  report.success_rate = 1.0 / 3.0;
  report.actor_loss = -0.123456789;
  report.critic_loss = 12345678.9;
  report.rnd_loss = 1.0e-7;
  report.weight_mean = std::nan("");
  report.weight_max = 2.0;
  report.time_total_s = 3600.123456;
  report.time_env_s = 0.0004;
  report.time_update_s = 1234.5;
  EXPECT_EQ(ProgressLog::format_row(ProgressLog::row_of(report, 157)),
            "3,157,123456789012,2469135780,987654321,0.333333,-0.123457,1.23457e+07,1e-07,nan,2,"
            "3600.123,0.000,1234.500");
}

TEST_F(ProgressLogTest, NewRunReplacesAnExistingFile) {
  write_rows(3);
  ProgressLog log(path_, 0);
  EXPECT_EQ(file_text(path_), std::string(kHeader) + "\n");
  EXPECT_EQ(log.rows(), 0);
}

TEST_F(ProgressLogTest, CyclesMustIncrease) {
  ProgressLog log(path_, 0);
  log.append(report_of(0), 0);
  EXPECT_THROW(log.append(report_of(0), 0), std::invalid_argument);
  EXPECT_THROW(ProgressLog(folder_ / "other.csv", 0).append(report_of(0), -1),
               std::invalid_argument);
  log.append(report_of(5), 5);  // gaps are allowed
  EXPECT_EQ(ProgressLog::read(path_).size(), 2u);
}

// ---------------------------------------------------------------------------------------------
// Resume
// ---------------------------------------------------------------------------------------------

TEST_F(ProgressLogTest, ResumeKeepsExactlyTheRowsBeforeTheCheckpoint) {
  write_rows(5);
  const std::string before = file_text(path_);
  {
    ProgressLog log(path_, 3);  // the checkpoint holds cycles 0, 1, 2
    EXPECT_EQ(log.rows(), 3);
    const std::string kept = file_text(path_);
    // The kept part is byte for byte the old file's beginning: header and rows 0-2.
    ASSERT_LT(kept.size(), before.size());
    EXPECT_EQ(before.substr(0, kept.size()), kept);
    EXPECT_THROW(log.append(report_of(2), 2), std::invalid_argument);
    log.append(report_of(3), 3);
    log.append(report_of(4), 4);
  }
  // The resumed run writes the same rows again: the same file as a run without the kill.
  EXPECT_EQ(file_text(path_), before);
  const auto rows = ProgressLog::read(path_);
  ASSERT_EQ(rows.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(rows[k].cycle, k);
}

TEST_F(ProgressLogTest, LastSuccessRateIsTheLastEvaluatedRowsAlsoAfterResume) {
  {
    ProgressLog log(path_, 0);
    EXPECT_FALSE(log.last_success_rate());  // no evaluation yet
    log.append(report_of(0), 0);
    EXPECT_FALSE(log.last_success_rate());
    log.append(report_of(1, true), 1);  // success 0.25
    log.append(report_of(2), 2);
    ASSERT_TRUE(log.last_success_rate());
    EXPECT_EQ(*log.last_success_rate(), 0.25);
    log.append(report_of(3, true), 3);  // success 0.75
    EXPECT_EQ(*log.last_success_rate(), 0.75);
  }
  // Resumed after 3 cycles: the evaluation of cycle 3 was dropped, cycle 1's is the last.
  {
    ProgressLog log(path_, 3);
    ASSERT_TRUE(log.last_success_rate());
    EXPECT_EQ(*log.last_success_rate(), 0.25);
  }
  // Resumed before any evaluated row: none.
  ProgressLog log(path_, 1);
  EXPECT_FALSE(log.last_success_rate());
}

TEST_F(ProgressLogTest, ResumeDropsAPartialLastLine) {
  write_rows(2);
  const std::string complete = file_text(path_);
  write_text(path_, complete + "2,2,300,6,1");  // killed while writing the row of cycle 2
  {
    ProgressLog log(path_, 10);
    EXPECT_EQ(log.rows(), 2);
    EXPECT_EQ(file_text(path_), complete);
    log.append(report_of(2), 2);
  }
  const auto rows = ProgressLog::read(path_);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2].env_steps, 300);
  EXPECT_EQ(rows[2].updates, 120);
}

TEST_F(ProgressLogTest, ResumeLeavesNoTemporaryFiles) {
  write_rows(4);
  ProgressLog log(path_, 2);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(folder_)) ++files;
  EXPECT_EQ(files, 1);
}

TEST_F(ProgressLogTest, ResumeStartsAfreshWithoutAFileOrWithAPartialHeader) {
  {
    ProgressLog log(path_, 7);  // progress.csv lost: start again
    EXPECT_EQ(log.rows(), 0);
  }
  EXPECT_EQ(file_text(path_), std::string(kHeader) + "\n");
  write_text(path_, "epoch,cycle,env_st");  // killed while writing the header
  ProgressLog log(path_, 7);
  EXPECT_EQ(file_text(path_), std::string(kHeader) + "\n");
}

TEST_F(ProgressLogTest, ResumeWithADifferentHeaderIsAnErrorNamingTheFile) {
  write_text(path_, "epoch,cycle,loss\n0,0,1.5\n");
  const std::string message = runtime_error_of([&] { ProgressLog log(path_, 1); });
  EXPECT_EQ(message.rfind(path_.string() + ":1: not a progress.csv header: 'epoch,cycle,loss'", 0),
            0u)
      << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_EQ(file_text(path_), "epoch,cycle,loss\n0,0,1.5\n");  // left as it was
  write_text(path_, "something else");                         // not even one line
  EXPECT_NE(runtime_error_of([&] { ProgressLog log(path_, 1); }).find(path_.string()),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------------------

TEST_F(ProgressLogTest, ReadRoundTrip) {
  write_rows(3);
  const auto rows = ProgressLog::read(path_);
  ASSERT_EQ(rows.size(), 3u);
  for (int cycle = 0; cycle < 3; ++cycle) {
    const rl::CycleReport report = report_of(cycle, cycle == 1);
    const ProgressRow& row = rows[cycle];
    EXPECT_EQ(row.epoch, report.epoch);
    EXPECT_EQ(row.cycle, cycle);
    EXPECT_EQ(row.env_steps, report.env_steps);
    EXPECT_EQ(row.episodes, report.episodes);
    EXPECT_EQ(row.updates, report.updates);
    EXPECT_EQ(row.success_rate.has_value(), cycle == 1);
    if (row.success_rate) {
      EXPECT_EQ(*row.success_rate, report.success_rate);
    }
    EXPECT_EQ(row.actor_loss, report.actor_loss);
    EXPECT_EQ(row.critic_loss, report.critic_loss);
    EXPECT_EQ(row.rnd_loss, report.rnd_loss);
    EXPECT_EQ(row.weight_mean, report.weight_mean);
    EXPECT_EQ(row.weight_max, report.weight_max);
    EXPECT_EQ(row.time_total_s, report.time_total_s);
    EXPECT_EQ(row.time_env_s, report.time_env_s);
    EXPECT_EQ(row.time_update_s, report.time_update_s);
    // Formatting the parsed row gives the line back.
    EXPECT_EQ(ProgressLog::format_row(row),
              ProgressLog::format_row(ProgressLog::row_of(report, cycle)));
  }
}

TEST_F(ProgressLogTest, ReadAcceptsNanCrLfAndIgnoresAPartialLastLine) {
  write_text(path_, std::string(kHeader) +
                        "\r\n0,0,1,1,1,,nan,inf,-inf,1,1,0.000,0.000,0.000\r\n"
                        "0,1,2,2,2,0.5,1,1,1,1,1,1.0");
  const auto rows = ProgressLog::read(path_);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(std::isnan(rows[0].actor_loss));
  EXPECT_EQ(rows[0].critic_loss, INFINITY);
  EXPECT_EQ(rows[0].rnd_loss, -INFINITY);
  EXPECT_FALSE(rows[0].success_rate.has_value());
}

TEST_F(ProgressLogTest, ReadErrorsNameFileAndLine) {
  const std::string good = "0,0,1,1,1,,1,1,1,1,1,0.000,0.000,0.000\n";
  const std::string file = path_.string();
  write_text(path_, std::string(kHeader) + "\n" + good + "0,1,x,1,1,,1,1,1,1,1,0,0,0\n");
  EXPECT_EQ(runtime_error_of([&] { ProgressLog::read(path_); }),
            file + ":3: column 'env_steps': 'x' is not an integer");
  write_text(path_, std::string(kHeader) + "\n0,1,2\n");
  EXPECT_EQ(runtime_error_of([&] { ProgressLog::read(path_); }),
            file + ":2: expected 14 fields, got 3");
  write_text(path_, std::string(kHeader) + "\n" + good + good + "0,1,1,1,1,0.5,1,,1,1,1,0,0,0\n");
  EXPECT_EQ(runtime_error_of([&] { ProgressLog::read(path_); }),
            file + ":4: column 'critic_loss': '' is not a number");
  write_text(path_, "a,b\n");
  EXPECT_EQ(runtime_error_of([&] { ProgressLog::read(path_); }).rfind(file + ":1: ", 0), 0u);
  write_text(path_, "");
  EXPECT_EQ(runtime_error_of([&] { ProgressLog::read(path_); }), file + ": no header line");
  EXPECT_EQ(runtime_error_of([&] { ProgressLog::read(folder_ / "missing.csv"); }),
            (folder_ / "missing.csv").string() + ": cannot open for reading");
}

TEST_F(ProgressLogTest, ResumeWithAMalformedKeptRowIsAnError) {
  write_text(path_, std::string(kHeader) + "\n0,0,1,1,1,,1,1,1,1,1,0,0\n");
  EXPECT_EQ(runtime_error_of([&] { ProgressLog log(path_, 1); }),
            path_.string() + ":2: expected 14 fields, got 13");
}

}  // namespace
}  // namespace nsr::experiments
