// Tests of `nsr plot` (run in-process through run_plot_command): fake run folders of 2 methods
// x 3 seeds with hand-written progress.csv and config.yaml, the tidy tables against
// hand-computed mean/std and IQM intervals, the figures (when a python3 with matplotlib
// exists), collecting runs from parent folders, and the error cases (which leave existing
// outputs untouched).

#include "experiments/cli/plot_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/cli/arguments.h"
#include "experiments/run_results.h"

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// The column order that progress_log.h writes.
const char* const kProgressHeader =
    "epoch,cycle,env_steps,episodes,updates,success_rate,actor_loss,critic_loss,rnd_loss,"
    "weight_mean,weight_max,time_total_s,time_env_s,time_update_s";

// The whole content of the file at `path` (empty when missing).
std::string read_file(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// Writes `text` to `path`, creating its folder.
void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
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

// Whether a Python interpreter that nsr plot would find can import matplotlib.
bool have_matplotlib() {
  return std::system(
             "{ python3 -c 'import matplotlib' || /usr/bin/python3 -c 'import matplotlib'; } "
             ">/dev/null 2>&1") == 0;
}

// What a run_plot_command call produced.
struct PlotResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `nsr plot` with `args`.
PlotResult plot(const PlotArguments& args) {
  std::ostringstream out;
  std::ostringstream err;
  PlotResult result;
  result.exit_code = run_plot_command(args, out, err);
  result.out = out.str();
  result.err = err.str();
  return result;
}

// The message of the exception of type E that `args` raise (empty, and a test failure, when
// none or another is raised).
template <typename E>
std::string error_of(const PlotArguments& args) {
  try {
    plot(args);
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception";
  return {};
}

// A fresh directory for one test's files, removed afterwards, with the fake runs:
//   runs/push_nsr/seed{0,1,2}   method nsr, 4 cycles (2 epochs of 2), evaluated after
//                               cycles 1 and 3: success 0.2/0.6, 0.4/0.8, 0.6/1.0; final
//                               time_total_s 10, 20, 30
//   runs/push_none/seed{0,1,2}  method none: 0.0/0.3, 0.1/0.5, and seed 2 stopped after
//                               cycle 1 with 0.2; final times 5, 7, 3; seed 1 has its
//                               columns in another order
// env_steps = 100 (cycle + 1).
class PlotCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("nsr_plot_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write_run("push_nsr", "nsr", 0, {std::nullopt, 0.2, std::nullopt, 0.6}, 10);
    write_run("push_nsr", "nsr", 1, {std::nullopt, 0.4, std::nullopt, 0.8}, 20);
    write_run("push_nsr", "nsr", 2, {std::nullopt, 0.6, std::nullopt, 1.0}, 30);
    write_run("push_none", "none", 0, {std::nullopt, 0.0, std::nullopt, 0.3}, 5);
    write_run("push_none", "none", 1, {std::nullopt, 0.1, std::nullopt, 0.5}, 7, true);
    write_run("push_none", "none", 2, {std::nullopt, 0.2}, 3);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes runs/<name>/seed<seed>/ with one progress row per entry of `success` (cycle i,
  // 2 cycles per epoch; time_total_s rising linearly to `final_time`).
  void write_run(const std::string& name, const std::string& method, int seed,
                 const std::vector<std::optional<double>>& success, double final_time,
                 bool permuted_columns = false) {
    const fs::path folder = run_folder(name, seed);
    write_file(folder / "config.yaml", "name: " + name + "\ntask: FetchPush\nmethod: " + method +
                                           "\nseed: " + std::to_string(seed) +
                                           "\nepochs: 2\ncycles_per_epoch: 2\n");
    std::string csv =
        permuted_columns
            ? "success_rate,time_total_s,cycle,env_steps,epoch,episodes,updates,actor_loss,"
              "critic_loss,rnd_loss,weight_mean,weight_max,time_env_s,time_update_s\n"
            : std::string(kProgressHeader) + "\n";
    const int n = static_cast<int>(success.size());
    for (int cycle = 0; cycle < n; ++cycle) {
      const std::string epoch = std::to_string(cycle / 2);
      const std::string steps = std::to_string(100 * (cycle + 1));
      std::ostringstream rate;
      if (success[cycle]) rate << *success[cycle];
      std::ostringstream time;
      time << final_time * (cycle + 1) / n;
      if (permuted_columns) {
        csv += rate.str() + "," + time.str() + "," + std::to_string(cycle) + "," + steps + "," +
               epoch + ",2,40,0.1,0.2,0.3,1.5,2.5,0.5,0.25\n";
      } else {
        csv += epoch + "," + std::to_string(cycle) + "," + steps + ",2,40," + rate.str() +
               ",0.1,0.2,0.3,1.5,2.5," + time.str() + ",0.5,0.25\n";
      }
    }
    write_file(folder / "progress.csv", csv);
  }

  // runs/<name>/seed<seed>.
  fs::path run_folder(const std::string& name, int seed) const {
    return dir_ / "runs" / name / ("seed" + std::to_string(seed));
  }
  // Arguments plotting every run to `figure` (in the test's directory).
  PlotArguments arguments(const std::string& figure = "fig.png") const {
    PlotArguments args;
    args.run_dirs = {(dir_ / "runs").string()};
    args.out = (dir_ / figure).string();
    return args;
  }
  // The names of the files in the test's directory, sorted (the runs/ folder left out).
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      if (entry.path().filename() != "runs") names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;  // the test's directory
};

// Skips the test when no python3 with matplotlib is installed.
#define REQUIRE_MATPLOTLIB()                                                      \
  do {                                                                            \
    if (!have_matplotlib()) GTEST_SKIP() << "python3 with matplotlib is missing"; \
  } while (0)

// Expects row `row` of a tidy curve table to be (task, method, x, value, low, high, n_seeds).
void expect_curve_row(const std::vector<std::string>& row, const std::string& method, int x,
                      double value, double low, double high, int n_seeds) {
  ASSERT_EQ(row.size(), 7u);
  EXPECT_EQ(row[0], "FetchPush");
  EXPECT_EQ(row[1], method);
  EXPECT_EQ(row[2], std::to_string(x));
  EXPECT_NEAR(std::stod(row[3]), value, 1e-12) << method << " x " << x;
  EXPECT_NEAR(std::stod(row[4]), low, 1e-12) << method << " x " << x;
  EXPECT_NEAR(std::stod(row[5]), high, 1e-12) << method << " x " << x;
  EXPECT_EQ(row[6], std::to_string(n_seeds));
}

// ---------------------------------------------------------------------------------------------
// Tables and figures
// ---------------------------------------------------------------------------------------------

// --stat mean over cycles: the tidy tables hold the hand-computed means and sample stds.
TEST_F(PlotCommandTest, MeanStdTablesAndFigures) {
  REQUIRE_MATPLOTLIB();
  const PlotResult result = plot(arguments());
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.out.find("FetchPush none: 3 runs, 2 points\n"), std::string::npos);
  EXPECT_NE(result.out.find("FetchPush nsr: 3 runs, 2 points\n"), std::string::npos);
  for (const std::string name : {"fig.png", "fig_time.png", "fig.csv", "fig_time.csv"}) {
    EXPECT_NE(result.out.find("wrote " + (dir_ / name).string() + "\n"), std::string::npos) << name;
  }
  EXPECT_EQ(files(), (std::vector<std::string>{"fig.csv", "fig.png", "fig_time.csv",
                                               "fig_time.png"}));  // no temporary files left

  const auto rows = read_csv(dir_ / "fig.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0],
            (std::vector<std::string>{"task", "method", "x", "value", "low", "high", "n_seeds"}));
  // x = cycles done = cycle + 1: the evaluations after cycles 1 and 3 are at x = 2 and 4.
  // none x=2: {0.0, 0.1, 0.2}: mean 0.1; deviations -0.1, 0, 0.1: std sqrt(0.02 / 2) = 0.1.
  expect_curve_row(rows[1], "none", 2, 0.1, 0.0, 0.2, 3);
  // none x=4: only seeds 0 and 1 got there: {0.3, 0.5}: mean 0.4, std sqrt(0.02 / 1).
  expect_curve_row(rows[2], "none", 4, 0.4, 0.4 - std::sqrt(0.02), 0.4 + std::sqrt(0.02), 2);
  // nsr x=2: {0.2, 0.4, 0.6}: mean 0.4, std sqrt((0.04 + 0 + 0.04) / 2) = 0.2.
  expect_curve_row(rows[3], "nsr", 2, 0.4, 0.2, 0.6, 3);
  // nsr x=4: {0.6, 0.8, 1.0}: mean 0.8, std 0.2.
  expect_curve_row(rows[4], "nsr", 4, 0.8, 0.6, 1.0, 3);

  const auto times = read_csv(dir_ / "fig_time.csv");
  ASSERT_EQ(times.size(), 3u);
  EXPECT_EQ(times[0],
            (std::vector<std::string>{"task", "method", "time_s_mean", "time_s_std", "n_seeds"}));
  // none: final times {5, 7, 3}: mean 5, std sqrt((0 + 4 + 4) / 2) = 2.
  EXPECT_EQ(times[1], (std::vector<std::string>{"FetchPush", "none", "5", "2", "3"}));
  // nsr: {10, 20, 30}: mean 20, std sqrt((100 + 0 + 100) / 2) = 10.
  EXPECT_EQ(times[2], (std::vector<std::string>{"FetchPush", "nsr", "20", "10", "3"}));

  const std::string png = read_file(dir_ / "fig.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 4), "\x89PNG");
  EXPECT_EQ(read_file(dir_ / "fig_time.png").substr(0, 4), "\x89PNG");
}

// --stat iqm: with 3 seeds nothing is trimmed (floor(3 / 4) = 0), so the IQM is the mean. The
// bootstrap interval is [min, max] of the seeds: a resample of only the lowest (or highest)
// seed has probability 1/27 = 3.7 % > 2.5 % (about 741 of 20000 resamples, far above the 500
// below the 2.5 % point), and with 2 seeds 1/4. So the bounds are hand-computable.
TEST_F(PlotCommandTest, IqmWithBootstrapInterval) {
  REQUIRE_MATPLOTLIB();
  PlotArguments args = arguments("iqm.svg");
  args.stat = "iqm";
  args.bootstrap = "20000";
  args.seed = "7";
  EXPECT_EQ(plot(args).exit_code, 0);
  const auto rows = read_csv(dir_ / "iqm.csv");
  ASSERT_EQ(rows.size(), 5u);
  expect_curve_row(rows[1], "none", 2, 0.1, 0.0, 0.2, 3);
  expect_curve_row(rows[2], "none", 4, 0.4, 0.3, 0.5, 2);
  expect_curve_row(rows[3], "nsr", 2, 0.4, 0.2, 0.6, 3);
  expect_curve_row(rows[4], "nsr", 4, 0.8, 0.6, 1.0, 3);
  const std::string svg = read_file(dir_ / "iqm.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(read_file(dir_ / "iqm_time.svg").find("<svg"), std::string::npos);
}

// --x epochs and --x env_steps relabel the same evaluations: epoch + 1 and env_steps.
TEST_F(PlotCommandTest, EpochsAndEnvStepsAxes) {
  REQUIRE_MATPLOTLIB();
  PlotArguments args = arguments("epochs.png");
  args.x = "epochs";
  EXPECT_EQ(plot(args).exit_code, 0);
  auto rows = read_csv(dir_ / "epochs.csv");
  ASSERT_EQ(rows.size(), 5u);
  expect_curve_row(rows[1], "none", 1, 0.1, 0.0, 0.2, 3);
  expect_curve_row(rows[4], "nsr", 2, 0.8, 0.6, 1.0, 3);

  args = arguments("steps.png");
  args.x = "env_steps";
  EXPECT_EQ(plot(args).exit_code, 0);
  rows = read_csv(dir_ / "steps.csv");
  ASSERT_EQ(rows.size(), 5u);
  expect_curve_row(rows[1], "none", 200, 0.1, 0.0, 0.2, 3);
  expect_curve_row(rows[4], "nsr", 400, 0.8, 0.6, 1.0, 3);
}

// Seed folders, experiment folders and the runs/ folder find the same runs; a run named twice
// (through its parent and itself) counts once.
TEST_F(PlotCommandTest, RunDirsMayBeSeedFoldersOrParents) {
  REQUIRE_MATPLOTLIB();
  PlotArguments all = arguments("all.png");
  PlotArguments each = arguments("each.png");
  each.run_dirs.clear();
  for (const std::string name : {"push_nsr", "push_none"}) {
    for (int seed = 0; seed < 3; ++seed) each.run_dirs.push_back(run_folder(name, seed).string());
  }
  PlotArguments overlapping = arguments("overlap.png");
  overlapping.run_dirs = {(dir_ / "runs" / "push_nsr").string(),
                          (dir_ / "runs" / "push_none").string() + "/",
                          run_folder("push_nsr", 1).string()};
  EXPECT_EQ(plot(all).exit_code, 0);
  EXPECT_EQ(plot(each).exit_code, 0);
  EXPECT_EQ(plot(overlapping).exit_code, 0);
  EXPECT_EQ(read_file(dir_ / "all.csv"), read_file(dir_ / "each.csv"));
  EXPECT_EQ(read_file(dir_ / "all.csv"), read_file(dir_ / "overlap.csv"));
  EXPECT_EQ(read_file(dir_ / "all_time.csv"), read_file(dir_ / "overlap_time.csv"));
}

// The same inputs give the same bytes, in every format (no dates in the metadata).
TEST_F(PlotCommandTest, FiguresAreDeterministic) {
  REQUIRE_MATPLOTLIB();
  for (const std::string extension : {".png", ".pdf", ".svg"}) {
    EXPECT_EQ(plot(arguments("a" + extension)).exit_code, 0);
    EXPECT_EQ(plot(arguments("b" + extension)).exit_code, 0);
    const std::string a = read_file(dir_ / ("a" + extension));
    EXPECT_FALSE(a.empty()) << extension;
    EXPECT_EQ(a, read_file(dir_ / ("b" + extension))) << extension;
    EXPECT_EQ(read_file(dir_ / ("a_time" + extension)), read_file(dir_ / ("b_time" + extension)))
        << extension;
  }
  EXPECT_EQ(read_file(dir_ / "a.pdf").substr(0, 5), "%PDF-");
}

// A run killed mid-write leaves a partial last line: it is ignored.
TEST_F(PlotCommandTest, PartialLastLineIsIgnored) {
  REQUIRE_MATPLOTLIB();
  const fs::path progress = run_folder("push_nsr", 0) / "progress.csv";
  write_file(progress, read_file(progress) + "2,4,500,2,40,0.");  // no line break
  EXPECT_EQ(plot(arguments()).exit_code, 0);
  EXPECT_EQ(read_csv(dir_ / "fig.csv").size(), 5u);
}

// Two folders with the same task, method and seed both count, with a warning naming them.
TEST_F(PlotCommandTest, RepeatedSeedsAreWarnedAbout) {
  REQUIRE_MATPLOTLIB();
  fs::create_directories(run_folder("push_nsr_again", 0).parent_path());
  fs::copy(run_folder("push_nsr", 0), run_folder("push_nsr_again", 0), fs::copy_options::recursive);
  const PlotResult result = plot(arguments());
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.err.find("nsr plot: warning: '" + run_folder("push_nsr", 0).string() +
                            "' and '" + run_folder("push_nsr_again", 0).string() +
                            "' are both FetchPush nsr seed 0; both count as seeds\n"),
            std::string::npos)
      << result.err;
  EXPECT_NE(result.out.find("FetchPush nsr: 4 runs, 2 points\n"), std::string::npos);
}

// The reader finds columns by name and keeps name, method, task, seed and the evaluations.
TEST_F(PlotCommandTest, RunResultsReadsConfigAndEvaluations) {
  const experiments::RunResults run = experiments::read_run_results(run_folder("push_none", 1));
  EXPECT_EQ(run.name, "push_none");
  EXPECT_EQ(run.method, "none");
  EXPECT_EQ(run.task, "FetchPush");
  EXPECT_EQ(run.seed, 1);
  ASSERT_EQ(run.evaluations.size(), 2u);
  EXPECT_EQ(run.evaluations[1].epoch, 1);
  EXPECT_EQ(run.evaluations[1].cycle, 3);
  EXPECT_EQ(run.evaluations[1].env_steps, 400);
  EXPECT_DOUBLE_EQ(run.evaluations[1].success_rate, 0.5);
  ASSERT_TRUE(run.final_time_total_s.has_value());
  EXPECT_DOUBLE_EQ(*run.final_time_total_s, 7.0);

  // Without name and seed keys: the experiment folder's name and the seed<k> folder's k.
  write_file(run_folder("push_none", 1) / "config.yaml", "task: FetchPush\nmethod: none\n");
  const experiments::RunResults bare = experiments::read_run_results(run_folder("push_none", 1));
  EXPECT_EQ(bare.name, "push_none");
  EXPECT_EQ(bare.seed, 1);

  // The curve is the label when there is one; an empty label (to_yaml's unset one) is none.
  write_file(run_folder("push_none", 1) / "config.yaml",
             "task: FetchPush\nmethod: none\nlabel: \"DDPG-HER 3x updates\"\n");
  EXPECT_EQ(experiments::read_run_results(run_folder("push_none", 1)).method,
            "DDPG-HER 3x updates");
  write_file(run_folder("push_none", 1) / "config.yaml",
             "task: FetchPush\nmethod: none\nlabel: \"\"\n");
  EXPECT_EQ(experiments::read_run_results(run_folder("push_none", 1)).method, "none");
}

// The subcommand's options bind to PlotArguments.
TEST(PlotCommandCliTest, OptionsBindToArguments) {
  CLI::App app{"nsr"};
  PlotArguments args;
  add_plot_command(app, args);
  // CLI11 takes a vector of arguments in reverse order.
  std::vector<std::string> arguments{"plot",   "runs/a", "runs/b", "--out",       "f.pdf", "--x",
                                     "epochs", "--stat", "iqm",    "--bootstrap", "1"};
  std::reverse(arguments.begin(), arguments.end());
  app.parse(arguments);
  EXPECT_EQ(args.run_dirs, (std::vector<std::string>{"runs/a", "runs/b"}));
  EXPECT_EQ(args.out, "f.pdf");
  EXPECT_EQ(args.x, "epochs");
  EXPECT_EQ(args.stat, "iqm");
  EXPECT_EQ(args.bootstrap, "1");
  EXPECT_FALSE(args.seed.has_value());
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

// Malformed options are usage errors, raised before any run is read.
TEST_F(PlotCommandTest, BadOptionsAreUsageErrors) {
  PlotArguments args = arguments("fig.jpg");
  EXPECT_NE(error_of<UsageError>(args).find("--out: expected a file name ending in .png, .pdf or "
                                            ".svg, got '"),
            std::string::npos);
  args = arguments();
  args.x = "steps";
  EXPECT_EQ(error_of<UsageError>(args), "--x: expected cycles, epochs or env_steps, got 'steps'");
  args = arguments();
  args.stat = "median";
  EXPECT_EQ(error_of<UsageError>(args), "--stat: expected mean or iqm, got 'median'");
  args = arguments();
  args.bootstrap = "100";
  EXPECT_NE(error_of<UsageError>(args).find("--bootstrap applies only to --stat iqm"),
            std::string::npos);
  args.stat = "iqm";
  args.bootstrap = "0";
  EXPECT_NE(error_of<UsageError>(args).find("--bootstrap"), std::string::npos);
  args.bootstrap = "100";
  args.seed = "-1";
  EXPECT_NE(error_of<UsageError>(args).find("--seed"), std::string::npos);
  args = arguments();
  args.run_dirs.clear();
  EXPECT_EQ(error_of<UsageError>(args), "no RUN_DIRS given");
  EXPECT_TRUE(files().empty());
}

// A RUN_DIR that does not exist or holds no run is a usage error naming it.
TEST_F(PlotCommandTest, RunDirsWithoutRunsAreUsageErrors) {
  PlotArguments args = arguments();
  args.run_dirs = {(dir_ / "missing").string()};
  EXPECT_EQ(error_of<UsageError>(args),
            "RUN_DIR '" + (dir_ / "missing").string() + "': no such directory");
  fs::create_directories(dir_ / "empty" / "seed0");
  write_file(dir_ / "empty" / "seed0" / "progress.csv", kProgressHeader);  // no config.yaml
  args.run_dirs = {(dir_ / "runs").string(), (dir_ / "empty").string()};
  EXPECT_EQ(error_of<UsageError>(args),
            "RUN_DIR '" + (dir_ / "empty").string() +
                "' holds no run (no folder with progress.csv and config.yaml)");
}

// A malformed progress.csv is a runtime error naming the file and line; an existing figure and
// its tables stay untouched and no temporary file is left.
TEST_F(PlotCommandTest, MalformedProgressNamesFileAndLine) {
  for (const std::string name : {"fig.png", "fig_time.png", "fig.csv", "fig_time.csv"}) {
    write_file(dir_ / name, "old " + name);
  }
  const fs::path progress = run_folder("push_nsr", 2) / "progress.csv";
  const std::string good = read_file(progress);
  // Line 3 is the row of cycle 1; its cycle field becomes "x1".
  std::string bad = good;
  const std::size_t line3 = bad.find('\n', bad.find('\n') + 1) + 1;
  bad.insert(bad.find(',', line3) + 1, "x");
  write_file(progress, bad);
  EXPECT_EQ(error_of<std::runtime_error>(arguments()),
            progress.string() + ":3: column 'cycle': expected an integer, got 'x1'");

  write_file(progress, good + "1,2,300\n");
  EXPECT_EQ(error_of<std::runtime_error>(arguments()),
            progress.string() + ":6: expected 14 comma-separated fields, got 3");

  write_file(progress, "epoch,cycle,env_steps,time_total_s\n0,0,100,1.0\n");
  EXPECT_EQ(error_of<std::runtime_error>(arguments()),
            progress.string() + ":1: the header has no column 'success_rate'");

  std::string nan_rate = good;
  nan_rate.replace(nan_rate.find(",0.6,"), 5, ",nan,");
  write_file(progress, nan_rate);
  EXPECT_NE(error_of<std::runtime_error>(arguments())
                .find(":3: column 'success_rate': expected a finite number, got 'nan'"),
            std::string::npos);

  write_file(progress, "");
  EXPECT_EQ(error_of<std::runtime_error>(arguments()),
            progress.string() + ": empty file (no header line)");

  for (const std::string name : {"fig.png", "fig_time.png", "fig.csv", "fig_time.csv"}) {
    EXPECT_EQ(read_file(dir_ / name), "old " + name);
  }
  EXPECT_EQ(files(),
            (std::vector<std::string>{"fig.csv", "fig.png", "fig_time.csv", "fig_time.png"}));
}

// A config.yaml without method or with malformed YAML names the file.
TEST_F(PlotCommandTest, MalformedConfigNamesFile) {
  const fs::path config = run_folder("push_none", 0) / "config.yaml";
  write_file(config, "task: FetchPush\nseed: 0\n");
  EXPECT_EQ(error_of<std::runtime_error>(arguments()), config.string() + ": no 'method' key");
  write_file(config, "task: FetchPush\nmethod: [none\n");
  EXPECT_NE(error_of<std::runtime_error>(arguments()).find(config.string() + ":"),
            std::string::npos);
  write_file(config, "task: FetchPush\nmethod: none\nseed: zero\n");
  EXPECT_EQ(error_of<std::runtime_error>(arguments()),
            config.string() + ":3: key 'seed': expected an integer");
}

// Runs without any evaluation give nothing to plot.
TEST_F(PlotCommandTest, NoEvaluationsIsAnError) {
  fs::remove_all(dir_ / "runs");
  write_run("fresh", "nsr", 0, {std::nullopt, std::nullopt}, 1);
  EXPECT_NE(error_of<std::runtime_error>(arguments()).find("no run has an evaluation yet"),
            std::string::npos);
  EXPECT_TRUE(files().empty());
}

// No Python with matplotlib: the one-line hint, and nothing written.
TEST_F(PlotCommandTest, MissingMatplotlibIsAClearError) {
  ::setenv("NSR_PYTHON", (dir_ / "no-such-python3").c_str(), 1);
  const std::string message = error_of<std::runtime_error>(arguments());
  ::unsetenv("NSR_PYTHON");
  EXPECT_EQ(message.rfind(kPlotNeedsMatplotlibMessage, 0), 0u) << message;
  EXPECT_TRUE(files().empty());
}

}  // namespace
}  // namespace nsr::cli
