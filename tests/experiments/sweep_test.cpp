// Tests of `nsr sweep` (experiments/sweep, experiments/cli/sweep_command): the grid and its
// errors, a parallel sweep over seeds and a --set option, skipping finished runs, continuing a
// sweep that was killed (no duplicated or missing progress rows), restarting a run killed before
// its first checkpoint, passing Ctrl-C on, stopping the runs of a sweep killed with SIGKILL, and
// the share of an MPI rank. The sweeps run in-process (run_nsr) or as a child process, and their
// runs are the built nsr (NSR_PROGRAM).

#include "experiments/sweep.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "experiments/progress_log.h"
#include "experiments/run_folder.h"
#include "sim/simulator_fingerprint.h"
#include "tests/experiments/child_process.h"
#include "tests/experiments/run_in_process.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;
using cli::test_support::run;
using cli::test_support::RunResult;
using ::nsr::test_support::read_text;
using ::nsr::test_support::wait_for;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// Cycles of a run of the tiny config: epochs x cycles_per_epoch.
constexpr int kCycles = 4 * 2;

// How often `needle` occurs in `text`.
int count_of(const std::string& text, const std::string& needle) {
  int count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size()))
    ++count;
  return count;
}

// True when `text` is exactly one line ending in a line break.
bool is_one_line(const std::string& text) {
  return !text.empty() && text.back() == '\n' && std::count(text.begin(), text.end(), '\n') == 1;
}

// Complete data rows of a progress.csv being written (lines after the header; 0 when missing).
int complete_rows(const fs::path& progress) {
  const std::string text = read_text(progress);
  const int lines = int(std::count(text.begin(), text.end(), '\n'));
  return std::max(0, lines - 1);
}

// Checks that the run at `folder` is finished and that its progress.csv has exactly the rows
// of cycles 0..kCycles-1, each once, in order, and only complete lines.
void expect_complete_progress(const fs::path& folder) {
  SCOPED_TRACE(folder.string());
  EXPECT_TRUE(RunFolder(folder).finished());
  const std::string text = read_text(folder / "progress.csv");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a partial last line";
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), kCycles + 1) << text;
  const std::vector<ProgressRow> rows = ProgressLog::read(folder / "progress.csv");
  ASSERT_EQ(rows.size(), std::size_t(kCycles)) << text;
  for (int i = 0; i < kCycles; ++i) EXPECT_EQ(rows[i].cycle, i) << text;
}

// Sets an environment variable for its lifetime (and removes it after).
class ScopedEnvironment {
 public:
  ScopedEnvironment(std::string name, const std::string& value) : name_(std::move(name)) {
    setenv(name_.c_str(), value.c_str(), 1);
  }
  ~ScopedEnvironment() { unsetenv(name_.c_str()); }

 private:
  std::string name_;
};

// ---------------------------------------------------------------------------------------------
// The fixture: a temporary folder with the tiny config
// ---------------------------------------------------------------------------------------------

class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("nsr_sweep_test_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    config_ = (root_ / "tiny.yaml").string();
    std::ofstream(config_) << "# FetchReach in about half a second per run.\n"
                           << "name: tiny\n"
                           << "task: FetchReach\n"
                           << "workers: 1\n"
                           << "epochs: 4\n"
                           << "cycles_per_epoch: 2\n"
                           << "updates_per_cycle: 2\n"
                           << "batch_size: 32\n"
                           << "hidden_size: 16\n"
                           << "rnd_hidden_size: 8\n"
                           << "buffer_size: 2000\n"
                           << "evaluation_episodes: 1\n"
                           << "checkpoint_every_epochs: 1\n"
                           << "runs_dir: " << (root_ / "runs").string() << "\n";
  }
  void TearDown() override { fs::remove_all(root_); }

  // Runs `nsr sweep CONFIG args...` in-process, its runs being the built nsr.
  RunResult sweep(const std::vector<std::string>& args,
                  const std::string& program = NSR_PROGRAM) const {
    std::vector<std::string> all{"sweep", config_, "--program", program};
    all.insert(all.end(), args.begin(), args.end());
    return run(all);
  }

  // Starts `nsr sweep CONFIG args...` as a child process in its own process group, its output
  // going to `output`. Returns its pid (also its process group).
  pid_t start_sweep_process(const std::vector<std::string>& args, const fs::path& output) const {
    std::vector<std::string> words{"sweep", config_};
    words.insert(words.end(), args.begin(), args.end());
    return ::nsr::test_support::start_process(NSR_PROGRAM, words, output);
  }

  // <runs_dir>/<name>/seed<seed>.
  fs::path run_folder(const std::string& name, int seed) const {
    return root_ / "runs" / name / ("seed" + std::to_string(seed));
  }

  fs::path root_;       // the temporary folder
  std::string config_;  // root_/tiny.yaml
};

// ---------------------------------------------------------------------------------------------
// The grid
// ---------------------------------------------------------------------------------------------

TEST(SweepGridTest, ParsesSeedSpecs) {
  EXPECT_EQ(parse_seed_spec("1-5"), (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(parse_seed_spec("0,2,7"), (std::vector<std::uint64_t>{0, 2, 7}));
  EXPECT_EQ(parse_seed_spec("3"), (std::vector<std::uint64_t>{3}));
  EXPECT_EQ(parse_seed_spec(" 1-2 , 9 "), (std::vector<std::uint64_t>{1, 2, 9}));
  for (const std::string bad :
       {"", "x", "1-", "-3", "1--2", "1.5", "5-1", "1,1", "1-3,2", "0-20000"}) {
    try {
      parse_seed_spec(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const SweepError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--seeds: ", 0), 0u) << e.what();
    }
  }
}

TEST(SweepGridTest, ParsesSetOptions) {
  const SweepSetting setting = parse_sweep_setting("method=none, nsr");
  EXPECT_EQ(setting.key, "method");
  EXPECT_EQ(setting.values, (std::vector<std::string>{"none", "nsr"}));
  for (const std::string bad :
       {"method", "=none", "method=", "method=none,", "method=a,a", "seed=1,2", "name=a,b"}) {
    try {
      parse_sweep_setting(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const SweepError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--set " + bad + ": ", 0), 0u) << e.what();
    }
  }
  EXPECT_EQ(folder_safe("1e-3"), "1e-3");
  EXPECT_EQ(folder_safe("a/b c"), "a_b_c");
}

TEST_F(SweepTest, PlansTheProductOfSettingsTimesSeedsWithDistinctNames) {
  const std::vector<SweepPoint> points = plan_sweep(
      config_, {1, 2},
      {parse_sweep_setting("method=none,nsr"), parse_sweep_setting("updates_per_cycle=2,3")},
      {"epochs=2"});
  ASSERT_EQ(points.size(), 8u);
  // The last setting varies fastest, the seeds fastest of all.
  EXPECT_EQ(points[0].overrides,
            (std::vector<std::string>{"epochs=2", "seed=1", "method=none", "updates_per_cycle=2",
                                      "name=tiny_method-none_updates_per_cycle-2",
                                      "label='nsr method=none updates_per_cycle=2'"}));
  // Each point is its own curve: the config's method (it has no label), then the settings.
  EXPECT_EQ(points[7].config.label, "nsr method=nsr updates_per_cycle=3");
  // A label-less config swept over methods alone keeps the method names.
  const std::vector<SweepPoint> methods =
      plan_sweep(config_, {1}, {parse_sweep_setting("method=none,nsr")}, {});
  EXPECT_EQ(methods[0].config.label, "");
  EXPECT_EQ(points[1].config.seed, 2u);
  EXPECT_EQ(points[2].config.updates_per_cycle, 3);
  EXPECT_EQ(points[7].config.method, "nsr");
  EXPECT_EQ(points[7].config.epochs, 2);
  EXPECT_EQ(points[7].folder, run_folder("tiny_method-nsr_updates_per_cycle-3", 2));
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(points[i].index, i);

  // Without --set options the name stays.
  const std::vector<SweepPoint> seeds_only = plan_sweep(config_, {4}, {}, {});
  ASSERT_EQ(seeds_only.size(), 1u);
  EXPECT_EQ(seeds_only[0].folder, run_folder("tiny", 4));
  EXPECT_EQ(train_command_line(config_, seeds_only[0], RunState::kNew),
            (std::vector<std::string>{"train", config_, "seed=4"}));
  EXPECT_EQ(train_command_line(config_, seeds_only[0], RunState::kResume),
            (std::vector<std::string>{"train", "--resume", run_folder("tiny", 4).string()}));

  // Values that only differ in characters a folder name cannot hold collide.
  EXPECT_THROW(plan_sweep(config_, {1}, {parse_sweep_setting("label=a/b,a_b")}, {}), SweepError);
  EXPECT_FALSE(fs::exists(root_ / "runs"));
}

TEST_F(SweepTest, BadSeedsSetKeysAndValuesGiveOneLineErrorsAndRunNothing) {
  struct Case {
    std::vector<std::string> args;
    std::string message;  // a part of the error line
  };
  const std::vector<Case> cases = {
      {{"--seeds", "1-x"}, "--seeds: expected seeds such as 1-5, 0,2,7 or 3, got '1-x'"},
      {{"--seeds", "3-1"}, "--seeds: the range '3-1' is reversed"},
      {{}, "--seeds is needed"},
      {{"--seeds", "1-2", "--set", "bogus=1,2"},
       "--set bogus=1,2: override 'bogus=1': unknown key"},
      {{"--seeds", "1-2", "--set", "method=none,bogus"},
       "--set method=none,bogus: override "
       "'method=bogus': key 'method': unknown"},
      {{"--seeds", "1-2", "--set", "method=none", "--set", "batch_size=32,0"},
       "--set batch_size=32,0: override 'batch_size=0'"},
      {{"--seeds", "1", "--set", "method"}, "--set method: expected KEY=VALUE1,VALUE2"},
      {{"--seeds", "1", "seed=3"}, "the seeds are set by --seeds"},
      {{"--seeds", "1", "epochs=0"}, "override 'epochs=0'"},
      {{"--seeds", "1", "--jobs", "0"}, "--jobs"},
  };
  for (const Case& c : cases) {
    const RunResult result = sweep(c.args);
    std::string line;
    for (const std::string& arg : c.args) line += arg + " ";
    SCOPED_TRACE(line);
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_TRUE(is_one_line(result.err)) << result.err;
    EXPECT_EQ(result.err.rfind("nsr sweep: error: ", 0), 0u) << result.err;
    EXPECT_NE(result.err.find(c.message), std::string::npos) << result.err;
    EXPECT_TRUE(result.out.empty()) << result.out;
  }
  EXPECT_FALSE(fs::exists(root_ / "runs"));
}

// ---------------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------------

TEST_F(SweepTest, RunsTheGridInParallelAndSkipsFinishedRuns) {
  const RunResult first = sweep({"--seeds", "1-2", "--set", "method=none,nsr", "--jobs", "2"});
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  EXPECT_EQ(count_of(first.out, "] started "), 4) << first.out;
  EXPECT_EQ(count_of(first.out, "] finished "), 4) << first.out;
  EXPECT_NE(first.out.find("4 runs: 4 finished, 0 skipped, 0 failed"), std::string::npos)
      << first.out;
  // Two at a time: the first two runs start before any finishes.
  std::istringstream lines(first.out);
  std::vector<std::string> line(3);
  for (std::string& l : line) std::getline(lines, l);
  EXPECT_NE(line[1].find("] started "), std::string::npos) << first.out;
  EXPECT_NE(line[2].find("] started "), std::string::npos) << first.out;
  for (const std::string method : {"none", "nsr"}) {
    for (const int seed : {1, 2}) {
      const fs::path folder = run_folder("tiny_method-" + method, seed);
      expect_complete_progress(folder);
      const ExperimentConfig config = RunFolder(folder).load_config();
      EXPECT_EQ(config.method, method);
      EXPECT_EQ(config.seed, std::uint64_t(seed));
      EXPECT_NE(read_text(folder / "sweep.log").find("nsr train"), std::string::npos);
    }
  }

  const RunResult again = sweep({"--seeds", "1-2", "--set", "method=none,nsr", "--jobs", "2"});
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_EQ(count_of(again.out, "] skipped "), 4) << again.out;
  EXPECT_EQ(count_of(again.out, "] started "), 0) << again.out;
  EXPECT_NE(again.out.find("0 finished, 4 skipped, 0 failed"), std::string::npos) << again.out;
}

TEST_F(SweepTest, KilledSweepSkipsFinishedRunsAndResumesTheOtherFromItsCheckpoint) {
  // Slower runs (16 rollouts a cycle, about 0.3 s) with a checkpoint every 2 epochs (4 cycles),
  // so that the sweep is caught with rows after the second run's checkpoint.
  const std::vector<std::string> args{
      "--seeds", "1-2", "--jobs", "1", "rollouts_per_worker=16", "checkpoint_every_epochs=2"};
  const fs::path first = run_folder("tiny", 1);
  const fs::path second = run_folder("tiny", 2);
  const pid_t pid = start_sweep_process(args, root_ / "killed_sweep.out");
  ASSERT_GT(pid, 0);
  const bool caught = wait_for(
      [&] {
        const int rows = complete_rows(second / "progress.csv");
        return RunFolder(first).finished() && RunFolder(second).has_checkpoint() && rows >= 6 &&
               rows < kCycles;
      },
      40.0);
  const int rows_at_kill = complete_rows(second / "progress.csv");
  kill(-pid, SIGKILL);  // the sweep and its run
  int status = 0;
  waitpid(pid, &status, 0);
  wait_for([&] { return kill(-pid, 0) != 0; }, 2.0);  // the run gone too
  ASSERT_TRUE(caught) << "not caught mid-way (rows of the second run: " << rows_at_kill << "):\n"
                      << read_text(root_ / "killed_sweep.out");
  ASSERT_FALSE(RunFolder(second).finished());

  const RunResult again = sweep(args);
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("] skipped   " + first.string()), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("] resumed   " + second.string()), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("0 failed"), std::string::npos) << again.out;
  const std::string log = read_text(second / "train.log");
  EXPECT_NE(log.find("resumed at cycle 4"), std::string::npos) << log;
  EXPECT_GT(rows_at_kill, 4) << "no rows after the checkpoint to cut";
  EXPECT_EQ(count_of(read_text(first / "train.log"), "resumed"), 0);
  expect_complete_progress(first);
  expect_complete_progress(second);
}

// A stopped run made with another simulator build is not resumed (that would mix two
// simulators): its folder is moved aside, whole, and the run starts again.
TEST_F(SweepTest, RunOfAnotherSimulatorBuildIsMovedAsideAndStartsAgain) {
  ASSERT_EQ(sweep({"--seeds", "1"}).exit_code, 0);
  const fs::path folder = run_folder("tiny", 1);
  fs::remove(folder / "finished");
  const fs::path metadata = folder / "metadata.yaml";
  std::string text = read_text(metadata);
  const std::string own = "simulator: \"" + sim::default_simulator_fingerprint() + "\"";
  ASSERT_NE(text.find(own), std::string::npos) << text;
  text.replace(text.find(own), own.size(), "simulator: \"0000000000000000\"");
  std::ofstream(metadata) << text;
  ASSERT_EQ(run_state(RunFolder(folder), sim::default_simulator_fingerprint()), RunState::kStale);
  ASSERT_EQ(run_state(RunFolder(folder), "0000000000000000"), RunState::kResume);

  const RunResult again = sweep({"--seeds", "1"});
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  const fs::path aside = folder.string() + ".stale-0000000000000000";
  EXPECT_NE(again.out.find("] restarted " + folder.string() +
                           " (made with another simulator build, 0000000000000000: moved to " +
                           aside.string() + ")"),
            std::string::npos)
      << again.out;
  EXPECT_TRUE(fs::exists(aside / "checkpoint.ckpt"));
  EXPECT_TRUE(fs::exists(folder / "finished"));
  EXPECT_EQ(RunFolder(folder).recorded_simulator(), sim::default_simulator_fingerprint());
}

TEST_F(SweepTest, RunKilledBeforeItsFirstCheckpointStartsAgainFromScratch) {
  ASSERT_EQ(sweep({"--seeds", "1"}).exit_code, 0);
  const fs::path folder = run_folder("tiny", 1);
  // As if killed before its first checkpoint: a config.yaml and rows, no checkpoint.
  fs::remove(folder / "checkpoint.ckpt");
  fs::remove(folder / "finished");
  ASSERT_EQ(run_state(RunFolder(folder), sim::default_simulator_fingerprint()), RunState::kRestart);

  const RunResult again = sweep({"--seeds", "1"});
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("] restarted " + folder.string() +
                           " (it had no checkpoint: its old files were removed)"),
            std::string::npos)
      << again.out;
  expect_complete_progress(folder);
  const std::string log = read_text(folder / "train.log");
  EXPECT_EQ(count_of(log, "started: "), 1) << log;  // the old log went with the old files
  EXPECT_EQ(count_of(read_text(folder / "sweep.log"), "=== "), 2);  // sweep.log is kept
}

TEST_F(SweepTest, InterruptIsPassedOnToTheRunsWhichCheckpointAndStop) {
  const std::vector<std::string> args{"--seeds", "1-2", "--jobs", "2", "rollouts_per_worker=16"};
  const fs::path output = root_ / "interrupted_sweep.out";
  const pid_t pid = start_sweep_process(args, output);
  ASSERT_GT(pid, 0);
  const bool running = wait_for(
      [&] {
        return complete_rows(run_folder("tiny", 1) / "progress.csv") >= 1 &&
               complete_rows(run_folder("tiny", 2) / "progress.csv") >= 1;
      },
      30.0);
  kill(pid, SIGINT);  // the sweep only: it passes it on
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(running) << read_text(output);
  ASSERT_TRUE(WIFEXITED(status)) << read_text(output);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(output);
  const std::string text = read_text(output);
  EXPECT_NE(text.find("passing Ctrl-C on to 2 runs"), std::string::npos) << text;
  EXPECT_EQ(count_of(text, "] stopped "), 2) << text;
  for (const int seed : {1, 2}) {
    const fs::path folder = run_folder("tiny", seed);
    EXPECT_NE(read_text(folder / "train.log").find("stopped at cycle"), std::string::npos);
    EXPECT_TRUE(RunFolder(folder).has_checkpoint());
    EXPECT_FALSE(RunFolder(folder).finished());
  }

  const RunResult again = sweep(args);
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_EQ(count_of(again.out, "] resumed "), 2) << again.out;
  for (const int seed : {1, 2}) expect_complete_progress(run_folder("tiny", seed));
}

TEST_F(SweepTest, SweepKilledWithSigkillStopsItsRunAtACheckpoint) {
  const std::vector<std::string> args{"--seeds", "1", "rollouts_per_worker=16"};
  const fs::path folder = run_folder("tiny", 1);
  const fs::path output = root_ / "killed_sweep.out";
  const pid_t pid = start_sweep_process(args, output);
  ASSERT_GT(pid, 0);
  const bool running = wait_for(
      [&] {
        return RunFolder(folder).has_checkpoint() && complete_rows(folder / "progress.csv") >= 3;
      },
      30.0);
  kill(pid, SIGKILL);  // the sweep only: the kernel passes SIGINT on to its run
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(running) << read_text(output);
  EXPECT_TRUE(wait_for(
      [&] { return read_text(folder / "train.log").find("stopped at cycle") != std::string::npos; },
      30.0))
      << read_text(folder / "train.log");
  EXPECT_FALSE(RunFolder(folder).finished());
  const RunResult again = sweep(args);
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("] resumed   " + folder.string()), std::string::npos) << again.out;
  expect_complete_progress(folder);
}

TEST_F(SweepTest, UnderMpirunEachRankRunsItsShare) {
  const ScopedEnvironment size("OMPI_COMM_WORLD_SIZE", "2");
  const ScopedEnvironment rank("OMPI_COMM_WORLD_RANK", "1");
  const RunResult result = sweep({"--seeds", "1-4", "--jobs", "2"});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("rank 1: nsr sweep: 4 runs (4 seeds x 1 setting), 2 of them on rank 1 "
                            "of 2"),
            std::string::npos)
      << result.out;
  // Grid points 1 and 3 (from 0): seeds 2 and 4.
  expect_complete_progress(run_folder("tiny", 2));
  expect_complete_progress(run_folder("tiny", 4));
  EXPECT_FALSE(fs::exists(run_folder("tiny", 1)));
  EXPECT_FALSE(fs::exists(run_folder("tiny", 3)));
}

TEST_F(SweepTest, RunsDoNotSeeMpiVariablesAndFailuresAreReported) {
  // A stand-in for nsr that prints its environment and fails.
  const fs::path program = root_ / "fake_nsr.sh";
  std::ofstream(program) << "#!/bin/sh\nenv\nexit 3\n";
  fs::permissions(program, fs::perms::owner_all);
  const ScopedEnvironment size("OMPI_COMM_WORLD_SIZE", "2");
  const ScopedEnvironment rank("OMPI_COMM_WORLD_RANK", "0");
  const ScopedEnvironment pmix("PMIX_RANK", "0");
  const ScopedEnvironment pmi("PMI_RANK", "0");
  const ScopedEnvironment marker("NSR_SWEEP_TEST_MARKER", "kept");
  const RunResult result = sweep({"--seeds", "1-2"}, program.string());
  EXPECT_EQ(result.exit_code, 1) << result.out << result.err;
  EXPECT_NE(result.out.find("] failed    " + run_folder("tiny", 1).string() + " (exit code 3"),
            std::string::npos)
      << result.out;
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  const std::string log = read_text(run_folder("tiny", 1) / "sweep.log");
  EXPECT_NE(log.find("NSR_SWEEP_TEST_MARKER=kept"), std::string::npos) << log;
  EXPECT_EQ(log.find("OMPI_"), std::string::npos) << log;
  EXPECT_EQ(log.find("PMIX_"), std::string::npos) << log;
  EXPECT_EQ(log.find("PMI_"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(run_folder("tiny", 2)));  // rank 1's
}

}  // namespace
}  // namespace nsr::experiments
