// Tests of `nsr rollout`: usage errors, action-file errors that leave --out untouched, the CSV
// (rows, episodes, nan object columns, overrides), the success rate and determinism. The
// command runs in-process through nsr::cli::run_nsr with string streams.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "experiments/cli/app.h"
#include "experiments/cli/rollout_command.h"
#include "tests/experiments/run_in_process.h"

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

using test_support::run;
using test_support::RunResult;

// True when `text` is exactly one line ending in a line break.
bool is_one_line(const std::string& text) {
  return !text.empty() && text.back() == '\n' && std::count(text.begin(), text.end(), '\n') == 1;
}

// The whole content of the file at `path` (empty when missing).
std::string read_file(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// The CSV at `path` as rows of fields; the header is row 0.
std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream stream(read_file(path));
  for (std::string line; std::getline(stream, line);) {
    std::vector<std::string> fields;
    std::istringstream fields_stream(line);
    for (std::string field; std::getline(fields_stream, field, ',');) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

// Column indices of the CSV.
enum Column { kEpisode = 0, kT = 1, kGripX = 2, kGripY = 3, kObjX = 5, kObjY = 6, kGoalX = 14 };
// Number of CSV columns.
constexpr std::size_t kColumns = 19;
// The action file of 60 actions (lift, move, descend).
const std::string kPush60 = "tests/data/actions/push_60.actions";

// The success rate of a "success_rate: X" line, or -1 when the output is not that one line.
double success_rate_of(const std::string& out) {
  const std::string label = "success_rate: ";
  if (!is_one_line(out) || out.rfind(label, 0) != 0) return -1.0;
  return std::stod(out.substr(label.size()));
}

// A fresh directory for one test's files, removed afterwards.
class RolloutTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("nsr_rollout_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A path in the test's directory.
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // The names of the files in the test's directory, sorted.
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;  // the test's directory
};

// ---------------------------------------------------------------------------------------------
// Help and usage errors
// ---------------------------------------------------------------------------------------------

TEST_F(RolloutTest, HelpMentionsRollout) {
  const RunResult help = run({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("rollout"), std::string::npos) << help.out;

  const RunResult rollout = run({"rollout", "--help"});
  EXPECT_EQ(rollout.exit_code, 0);
  for (const char* flag : {"--env", "--seed", "--episodes", "--policy", "--actions", "--object-xy",
                           "--goal", "--gripper-xy", "--out", "--verbose"}) {
    EXPECT_NE(rollout.out.find(flag), std::string::npos) << flag << "\n" << rollout.out;
  }
}

TEST_F(RolloutTest, UnknownEnvIsOneLineExitTwoListingIds) {
  const RunResult result = run({"rollout", "--env", "FetchFly"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_EQ(result.err.rfind("nsr rollout: error: --env: unknown environment 'FetchFly'", 0), 0u)
      << result.err;
  for (const char* id : {"FetchReach", "FetchPushDense", "FetchPickAndPlace", "FetchSlide"}) {
    EXPECT_NE(result.err.find(id), std::string::npos) << result.err;
  }
  EXPECT_TRUE(result.out.empty()) << result.out;
}

TEST_F(RolloutTest, MalformedOrConflictingOptionsExitTwo) {
  const std::vector<std::vector<std::string>> cases = {
      {"rollout"},                                              // no --env
      {"rollout", "--env", "FetchPush", "--policy", "clever"},  // unknown policy
      {"rollout", "--env", "FetchPush", "--actions", kPush60, "--policy", "zero"},  // both
      {"rollout", "--env", "FetchPush", "--episodes", "0"},
      {"rollout", "--env", "FetchPush", "--seed", "-1"},
      {"rollout", "--env", "FetchPush", "--goal", "1,2"},
      {"rollout", "--env", "FetchPush", "--object-xy", "1,nan"},
      {"rollout", "--env", "FetchReach", "--object-xy", "1.3,0.7"},  // Reach has no object
      {"rollout", "--env", "FetchPush", "--gripper-xy", "1.35"},
      {"rollout", "--env", "FetchPush", "--gripper-xy", "1.35,0.75,0.41"},
      {"rollout", "--env", "FetchPush", "--gripper-xy", "1.35,far"},
  };
  for (const auto& args : cases) {
    const RunResult result = run(args);
    EXPECT_EQ(result.exit_code, 2) << args.back();
    EXPECT_TRUE(is_one_line(result.err)) << result.err;
    EXPECT_EQ(result.err.rfind("nsr rollout: error:", 0), 0u) << result.err;
    EXPECT_TRUE(result.out.empty()) << result.out;
  }
}

// ---------------------------------------------------------------------------------------------
// Action-file and output errors
// ---------------------------------------------------------------------------------------------

// A bad line fails with its file and line number, and a pre-existing --out stays as it was
// (no temporary file left behind either).
TEST_F(RolloutTest, BadActionLineExitsOneAndLeavesOutUntouched) {
  const std::string out = path("existing.csv");
  std::ofstream(out) << "precious\n";
  for (const auto& [file, line] : {std::pair<std::string, int>{"bad_count.actions", 3},
                                   std::pair<std::string, int>{"bad_number.actions", 4}}) {
    const std::string actions = "tests/data/actions/" + file;
    const RunResult result =
        run({"rollout", "--env", "FetchPush", "--actions", actions, "--out", out});
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_TRUE(is_one_line(result.err)) << result.err;
    EXPECT_NE(result.err.find(actions + ":" + std::to_string(line) + ": expected 4 numbers, got"),
              std::string::npos)
        << result.err;
    EXPECT_TRUE(result.out.empty()) << result.out;
    EXPECT_EQ(read_file(out), "precious\n");
    EXPECT_EQ(files(), std::vector<std::string>{"existing.csv"});
  }
}

TEST_F(RolloutTest, ActionFileWithoutActionsExitsOne) {
  const RunResult result = run({"rollout", "--env", "FetchPush", "--actions",
                                "tests/data/actions/no_actions.actions", "--out", path("a.csv")});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_NE(result.err.find("no_actions.actions: no actions"), std::string::npos) << result.err;
  EXPECT_TRUE(files().empty());
}

TEST_F(RolloutTest, UnwritableOutExitsOne) {
  const std::string out = path("no_such_dir/a.csv");
  const RunResult result = run({"rollout", "--env", "FetchReach", "--out", out});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_NE(result.err.find(out), std::string::npos) << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
}

// ---------------------------------------------------------------------------------------------
// The CSV
// ---------------------------------------------------------------------------------------------

// A 60-action replay over two episodes: 61 rows (t = 0..60) for each of episodes 0 and 1, past
// the 50-step time limit.
TEST_F(RolloutTest, ReplayGivesOneRowPerStateAndEpisode) {
  const std::string csv = path("push.csv");
  const RunResult result =
      run({"rollout", "--env", "FetchPush", "--actions", kPush60, "--episodes", "2", "--out", csv});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_GE(success_rate_of(result.out), 0.0) << result.out;
  EXPECT_TRUE(result.err.empty()) << result.err;
  EXPECT_EQ(files(), std::vector<std::string>{"push.csv"});

  const std::string text = read_file(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), kRolloutCsvHeader);
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), 1u + 2u * 61u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), kColumns) << i;
    EXPECT_EQ(rows[i][kEpisode], std::to_string((i - 1) / 61)) << i;
    EXPECT_EQ(rows[i][kT], std::to_string((i - 1) % 61)) << i;
    for (const std::string& field : rows[i]) EXPECT_NE(field, "nan") << i;
  }
}

// Episode 1 of a run with seed 0 is episode 0 of a run with seed 1, bit for bit (a reset leaves
// nothing of the previous episode behind).
TEST_F(RolloutTest, EpisodeSeedIsSeedPlusEpisode) {
  const std::string two = path("two.csv");
  const std::string one = path("one.csv");
  ASSERT_EQ(
      run({"rollout", "--env", "FetchPush", "--actions", kPush60, "--episodes", "2", "--out", two})
          .exit_code,
      0);
  ASSERT_EQ(
      run({"rollout", "--env", "FetchPush", "--actions", kPush60, "--seed", "1", "--out", one})
          .exit_code,
      0);
  const auto rows_two = read_csv(two);
  const auto rows_one = read_csv(one);
  ASSERT_EQ(rows_two.size(), 1u + 2u * 61u);
  ASSERT_EQ(rows_one.size(), 1u + 61u);
  for (std::size_t t = 0; t <= 60; ++t) {
    const std::vector<std::string>& expected = rows_two[1 + 61 + t];
    const std::vector<std::string>& actual = rows_one[1 + t];
    ASSERT_EQ(actual.size(), kColumns);
    ASSERT_EQ(expected.size(), kColumns);
    EXPECT_EQ(actual[kT], expected[kT]);
    for (std::size_t c = kT + 1; c < kColumns; ++c)
      EXPECT_EQ(actual[c], expected[c]) << "t = " << t << ", column " << c;
  }
}

// Reach has no object: its seven object columns are nan; --goal shows in the goal columns.
TEST_F(RolloutTest, ReachHasNanObjectColumnsAndGoalOverride) {
  const std::string csv = path("reach.csv");
  const RunResult result =
      run({"rollout", "--env", "FetchReach", "--goal", "1.30,0.80,0.55", "--out", csv});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), 1u + 51u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), kColumns);
    for (int c = kObjX; c < kObjX + 7; ++c) EXPECT_EQ(rows[i][c], "nan") << i << " " << c;
    EXPECT_DOUBLE_EQ(std::stod(rows[i][kGoalX]), 1.30);
    EXPECT_DOUBLE_EQ(std::stod(rows[i][kGoalX + 1]), 0.80);
    EXPECT_DOUBLE_EQ(std::stod(rows[i][kGoalX + 2]), 0.55);
  }
}

// --object-xy places the object: row t = 0 has it there.
TEST_F(RolloutTest, ObjectOverrideShowsAtReset) {
  const std::string csv = path("push.csv");
  ASSERT_EQ(run({"rollout", "--env", "FetchPush", "--policy", "zero", "--object-xy", "1.25,0.8",
                 "--out", csv})
                .exit_code,
            0);
  const auto rows = read_csv(csv);
  ASSERT_GE(rows.size(), 2u);
  EXPECT_NEAR(std::stod(rows[1][kObjX]), 1.25, 1e-6);
  EXPECT_NEAR(std::stod(rows[1][kObjY]), 0.8, 1e-6);
}

// --gripper-xy starts every episode with the setup pull run towards there: row t = 0 of each
// episode has it (MuJoCo's start of the Push reference trace) within 1.6 cm, since the fingers
// land on the table and slide on, as the benchmark's setup does (1 mm in free space).
TEST_F(RolloutTest, GripperXyOverrideShowsAtReset) {
  const std::string csv = path("push.csv");
  const RunResult result = run({"rollout", "--env", "FetchPush", "--policy", "zero", "--episodes",
                                "2", "--gripper-xy", "1.348205767,0.748948842", "--out", csv});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), 1u + 2u * 51u);
  for (const std::size_t row : {std::size_t{1}, std::size_t{1 + 51}}) {
    ASSERT_EQ(rows[row].size(), kColumns);
    EXPECT_EQ(rows[row][kT], "0");
    EXPECT_NEAR(std::stod(rows[row][kGripX]), 1.348205767, 0.016) << row;
    EXPECT_NEAR(std::stod(rows[row][kGripY]), 0.748948842, 0.016) << row;
  }
}

// ---------------------------------------------------------------------------------------------
// Success rate and determinism
// ---------------------------------------------------------------------------------------------

// Stdout is the one success_rate line, a fraction in [0, 1]; --verbose adds one stderr line per
// episode.
TEST_F(RolloutTest, PrintsOneSuccessRateLine) {
  const RunResult result =
      run({"rollout", "--env", "FetchPush", "--policy", "random", "--episodes", "2", "--verbose"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const double rate = success_rate_of(result.out);
  EXPECT_GE(rate, 0.0) << result.out;
  EXPECT_LE(rate, 1.0) << result.out;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 2) << result.err;
}

// The scripted Reach policy (P control) reaches every goal.
TEST_F(RolloutTest, ScriptedReachAlwaysSucceeds) {
  const RunResult result = run({"rollout", "--env", "FetchReach", "--episodes", "3"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.out, "success_rate: 1.0000\n");
}

// The same command twice writes byte-identical CSVs.
TEST_F(RolloutTest, SameCommandGivesIdenticalCsv) {
  for (const char* policy : {"random", "scripted"}) {
    std::string csv[2];
    for (int i = 0; i < 2; ++i) {
      const std::string out = path("run" + std::to_string(i) + ".csv");
      const RunResult result = run({"rollout", "--env", "FetchPickAndPlace", "--policy", policy,
                                    "--seed", "7", "--episodes", "2", "--out", out});
      ASSERT_EQ(result.exit_code, 0) << result.err;
      csv[i] = read_file(out);
    }
    EXPECT_FALSE(csv[0].empty());
    EXPECT_EQ(csv[0], csv[1]) << policy;
  }
}

// Under 30 full +x actions the grip stops where MuJoCo 2.2.2's does (a trace of the same actions on
// the Gymnasium-Robotics Reach scene: x 1.548183); with --approximate-joints about 2 cm further.
TEST_F(RolloutTest, TheArmStopsAtMujocosReachUnlessApproximate) {
  const std::string actions = path("plus_x.actions");
  {
    std::ofstream file(actions);
    for (int i = 0; i < 30; ++i) file << "1 0 0 0\n";
  }
  double x[2] = {0, 0};
  for (int exact = 0; exact < 2; ++exact) {
    const std::string csv = path("reach.csv");
    std::vector<std::string> argv = {"rollout", "--env", "FetchReach", "--actions",
                                     actions,   "--out", csv};
    if (!exact) argv.push_back("--approximate-joints");
    const RunResult result = run(argv);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const auto rows = read_csv(csv);
    ASSERT_EQ(rows.size(), 32u);
    x[exact] = std::stod(rows.back()[kGripX]);
  }
  EXPECT_NEAR(x[1], 1.548183, 0.0005);
  EXPECT_GT(x[0] - x[1], 0.01);
}

}  // namespace
}  // namespace nsr::cli
