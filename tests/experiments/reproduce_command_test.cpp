// `nsr reproduce fig3 --profile smoke`: the whole pipeline of a paper figure (sweeps of the six
// configs over two seeds as child processes, then the plot). The tidy table behind the figure
// must hold one curve per task and method whose numbers are the seeds' mean of the success rates
// in the runs' progress.csv files.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "experiments/progress_log.h"
#include "tests/experiments/run_in_process.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;

// The comma-separated fields of a line.
std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ',')) fields.push_back(field);
  return fields;
}

TEST(ReproduceCommand, Figure3SmokeTableMatchesTheRuns) {
  const fs::path folder =
      fs::temp_directory_path() / ("nsr_reproduce_test_" + std::to_string(getpid()));
  fs::remove_all(folder);
  const auto result = test_support::run(
      {"reproduce", "fig3", "--profile", "smoke", "--runs-dir", (folder / "runs").string(), "--out",
       (folder / "fig3.png").string(), "--jobs", "2", "--program", NSR_PROGRAM});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_TRUE(fs::exists(folder / "fig3.png"));
  EXPECT_TRUE(fs::exists(folder / "fig3_time.png"));

  // The seeds' success rates per (task, label, x = cycles done), from the runs.
  const std::map<std::string, std::string> labels = {{"ddpg_her", "DDPG-HER"}, {"nsr", "NSR"}};
  const std::map<std::string, std::string> tasks = {
      {"reach", "FetchReach"}, {"push", "FetchPush"}, {"pick_and_place", "FetchPickAndPlace"}};
  std::map<std::tuple<std::string, std::string, long>, std::vector<double>> expected;
  for (const auto& [task_key, task] : tasks)
    for (const auto& [label_key, label] : labels)
      for (int seed : {0, 1}) {
        const fs::path progress = folder / "runs" / "smoke" /
                                  ("fig3_" + task_key + "_" + label_key) /
                                  ("seed" + std::to_string(seed)) / "progress.csv";
        ASSERT_TRUE(fs::exists(progress)) << progress;
        for (const auto& row : experiments::ProgressLog::read(progress))
          if (row.success_rate)
            expected[{task, label, long(row.cycle + 1)}].push_back(*row.success_rate);
      }

  // The tidy table: task,method,x,value,low,high,n_seeds.
  std::ifstream table(folder / "fig3.csv");
  std::string line;
  ASSERT_TRUE(std::getline(table, line));
  EXPECT_EQ(line, "task,method,x,value,low,high,n_seeds");
  std::set<std::pair<std::string, std::string>> curves;
  int rows = 0;
  while (std::getline(table, line)) {
    const std::vector<std::string> f = fields_of(line);
    ASSERT_EQ(f.size(), 7u) << line;
    curves.insert({f[0], f[1]});
    const auto it = expected.find({f[0], f[1], std::stol(f[2])});
    ASSERT_NE(it, expected.end()) << line;
    const std::vector<double>& values = it->second;
    ASSERT_EQ(values.size(), 2u) << line;
    const double mean = (values[0] + values[1]) / 2.0;
    const double std = std::abs(values[0] - values[1]) / std::sqrt(2.0);
    EXPECT_NEAR(std::stod(f[3]), mean, 1e-9) << line;
    EXPECT_NEAR(std::stod(f[4]), mean - std, 1e-9) << line;
    EXPECT_NEAR(std::stod(f[5]), mean + std, 1e-9) << line;
    EXPECT_EQ(f[6], "2") << line;
    ++rows;
  }
  EXPECT_EQ(curves.size(), 6u);  // 3 tasks x 2 methods
  EXPECT_EQ(std::size_t(rows), expected.size());
  fs::remove_all(folder);
}

TEST(ReproduceCommand, UnknownFigureAndProfile) {
  auto result = test_support::run({"reproduce", "fig9"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("unknown figure 'fig9' (known: fig3, fig4, fig5, reuse)"),
            std::string::npos)
      << result.err;
  result = test_support::run({"reproduce", "fig3", "--profile", "huge"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("unknown profile 'huge' (known: paper, quick, smoke)"),
            std::string::npos)
      << result.err;
}

// A figure whose second config is bad: refused before the first config's sweep starts, with the
// config error naming the file (the data directory is a scratch one holding that figure and
// the project's robot).
TEST(ReproduceCommand, ABadConfigOfTheFigureIsRefusedBeforeAnyRun) {
  const fs::path data = nsr::test_support::fresh_test_folder("nsr_reproduce_test");
  fs::create_directories(data / "experiments" / "paper" / "figx");
  fs::create_directories(data / "experiments" / "paper" / "profiles");
  for (const char* folder : {"robots", "meshes"})  // the robot, for a data folder to be one
    fs::create_directory_symlink(fs::path(NSR_PROJECT_DIR) / folder, data / folder);
  std::ofstream(data / "experiments" / "paper" / "profiles" / "smoke.yaml")
      << "seeds: 1\nepochs: 1\n";
  std::ofstream(data / "experiments" / "paper" / "figx" / "a_good.yaml")
      << "name: good\ntask: FetchReach\nmethod: none\n";
  std::ofstream(data / "experiments" / "paper" / "figx" / "b_bad.yaml")
      << "name: bad\ntask: FetchReach\nmethod: none\nno_such_key: 1\n";
  const fs::path runs = data / "runs";
  ::setenv("NSR_BULLET_DATA_DIR", data.c_str(), 1);
  const auto result = test_support::run({"reproduce", "figx", "--runs-dir", runs.string()});
  ::unsetenv("NSR_BULLET_DATA_DIR");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("b_bad.yaml"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("no_such_key"), std::string::npos) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_FALSE(fs::exists(runs)) << "a run started before the bad config was refused";
  fs::remove_all(data);
}

}  // namespace
}  // namespace nsr::cli
