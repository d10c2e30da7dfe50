// kill -9 at random moments: `nsr train` and `nsr sweep` are started as child processes, killed
// with SIGKILL at random times a few times, started again each time (`nsr train --resume RUN`; the
// sweep resumes its unfinished runs by itself), and their final checkpoints and progress.csv must
// equal an uninterrupted run's byte for byte, except for the declared wall-clock fields
// (tests/experiments/fault_injection.h): no row lost or duplicated, no torn file.
// scripts/kill_soak.sh does the same with more kills.
//
// The random moments come from the seed NSR_KILL_SEED (default 14); each test prints its kill
// times, so a failure can be replayed.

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
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "experiments/progress_log.h"
#include "experiments/run_folder.h"
#include "tests/experiments/child_process.h"
#include "tests/experiments/fault_injection.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;
using ::nsr::test_support::checkpoint_state;
using ::nsr::test_support::ChildExit;
using ::nsr::test_support::files_below;
using ::nsr::test_support::progress_state;
using ::nsr::test_support::read_text;
using ::nsr::test_support::run_child;
using ::nsr::test_support::start_faulty_process;
using ::nsr::test_support::wait_for;

// Kills per test.
constexpr int kKills = 4;
// Cycles of a run of the config: epochs x cycles_per_epoch.
constexpr int kCycles = 4 * 3;
// Seeds of the sweep.
constexpr int kSweepSeeds = 3;

// Seconds since `start`.
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The seed of the kill times: NSR_KILL_SEED, else 14.
std::uint64_t kill_seed() {
  const char* text = std::getenv("NSR_KILL_SEED");
  return text ? std::strtoull(text, nullptr, 10) : 14;
}

// Complete data rows of a progress.csv (lines after the header; 0 when missing).
int complete_rows(const fs::path& progress) {
  const std::string text = read_text(progress);
  return std::max(0, int(std::count(text.begin(), text.end(), '\n')) - 1);
}

// Whether child `pid` has exited (reaped) within `timeout_s`; `status` gets its status.
bool exits_within(pid_t pid, double timeout_s, int& status) {
  return wait_for([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout_s);
}

// A random moment to kill a run at, spread over its whole life: one kill in four at a random
// time of its first `startup_s` (the program starting, the run folder created or resumed,
// progress.csv cut back), the others a random 0-150 ms after the runs' progress.csv files
// together reach a random number of rows past those they have (cycles, evaluations,
// checkpoints, sweeps starting their next run).
class KillMoments {
 public:
  // Moments of kills with the seed `seed` for runs of `total_rows` rows in all.
  KillMoments(std::uint64_t seed, int total_rows) : random_(seed), total_rows_(total_rows) {}

  // Waits for the next moment to kill `pid` at, given the rows written so far (`rows()`).
  // Returns "" when the process exited before it (then `status` holds its status), else
  // what the moment was.
  std::string wait(pid_t pid, const std::function<int()>& rows, int& status, double startup_s) {
    if (std::uniform_int_distribution<int>(0, 3)(random_) == 0) {
      const double delay_s = std::uniform_real_distribution<double>(0.0, startup_s)(random_);
      if (exits_within(pid, delay_s, status)) return "";
      return "at " + std::to_string(delay_s) + " s";
    }
    const int now = rows();
    const int target =
        std::uniform_int_distribution<int>(now, std::max(now, total_rows_ - 1))(random_);
    const double after_s = std::uniform_real_distribution<double>(0.0, 0.15)(random_);
    bool exited = false;
    wait_for(
        [&] {
          exited = ::waitpid(pid, &status, WNOHANG) == pid;
          return exited || rows() >= target;
        },
        120.0);
    if (exited || exits_within(pid, after_s, status)) return "";
    return std::to_string(after_s) + " s after row " + std::to_string(target);
  }

 private:
  std::mt19937_64 random_;
  int total_rows_;
};

// Files of a run folder that differ between a run and its resumed twin by design (wall-clock
// and session files): train.log, the TensorBoard event files (one per session) and the sweep's
// log. Returns the other files below `folder`.
std::set<std::string> compared_files(const fs::path& folder) {
  std::set<std::string> files;
  for (const std::string& file : files_below(folder))
    if (file != "train.log" && file != "sweep.log" && file.rfind("tensorboard/", 0) != 0)
      files.insert(file);
  return files;
}

// Checks the run at `resumed` against the uninterrupted run at `reference`: the same files (no
// stray temporary ones), the checkpoint and progress.csv equal but for their wall-clock fields,
// progress.csv only complete rows of cycles 0..kCycles-1, each once, `finished` and config.yaml
// (but for runs_dir) equal. (metadata.yaml records the start time and host.)
void expect_same_run(const fs::path& reference, const fs::path& resumed) {
  SCOPED_TRACE(resumed.string());
  ASSERT_TRUE(RunFolder(resumed).finished());
  EXPECT_EQ(compared_files(resumed), compared_files(reference)) << "stray or missing files";
  const fs::path checkpoint = "checkpoint.ckpt";
  EXPECT_EQ(fs::file_size(resumed / checkpoint), fs::file_size(reference / checkpoint));
  EXPECT_TRUE(checkpoint_state(resumed / checkpoint) == checkpoint_state(reference / checkpoint))
      << "the checkpoints differ beyond their wall-clock fields";
  const std::string progress = read_text(resumed / "progress.csv");
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back(), '\n') << "a torn last row";
  EXPECT_EQ(progress_state(resumed / "progress.csv"), progress_state(reference / "progress.csv"));
  const std::vector<ProgressRow> rows = ProgressLog::read(resumed / "progress.csv");
  ASSERT_EQ(rows.size(), std::size_t(kCycles)) << progress;
  for (int i = 0; i < kCycles; ++i) EXPECT_EQ(rows[i].cycle, i);
  EXPECT_EQ(read_text(resumed / "finished"), read_text(reference / "finished"));
  // The sweep's config.yaml names its runs folder; the train runs' too, which differ here.
  ExperimentConfig resumed_config = RunFolder(resumed).load_config();
  ExperimentConfig reference_config = RunFolder(reference).load_config();
  resumed_config.runs_dir = reference_config.runs_dir;
  // (to_yaml's first line is a comment naming the file it was read from.)
  const auto keys = [](const ExperimentConfig& config) {
    const std::string yaml = to_yaml(config);
    return yaml.substr(yaml.find('\n') + 1);
  };
  EXPECT_EQ(keys(resumed_config), keys(reference_config));
}

// ---------------------------------------------------------------------------------------------
// The fixture: a temporary folder with a small config (about 2 s a run)
// ---------------------------------------------------------------------------------------------

class KillResumeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = ::nsr::test_support::fresh_test_folder("nsr_kill_resume_test");
    config_ = (root_ / "small.yaml").string();
    std::ofstream(config_) << "# FetchReach, 2 workers, a checkpoint every epoch.\n"
                           << "name: small\n"
                           << "task: FetchReach\n"
                           << "workers: 2\n"
                           << "epochs: 4\n"
                           << "cycles_per_epoch: 3\n"
                           << "updates_per_cycle: 4\n"
                           << "batch_size: 32\n"
                           << "hidden_size: 16\n"
                           << "rnd_hidden_size: 8\n"
                           << "buffer_size: 2000\n"
                           << "evaluation_episodes: 1\n"
                           << "evaluate_every_cycle_epochs: 1\n"
                           << "checkpoint_every_epochs: 1\n";
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(root_);
  }

  // `nsr train` (or `nsr sweep`) of the config into `runs_dir`, run to its end.
  ChildExit run_to_end(const std::vector<std::string>& words, const std::string& label) {
    return run_child(NSR_PROGRAM, words, root_ / (label + ".out"));
  }

  fs::path root_;
  std::string config_;
};

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

TEST_F(KillResumeTest, TrainKilledAtRandomMomentsResumesToTheUninterruptedRunsFiles) {
  const fs::path reference_runs = root_ / "reference";
  const auto reference_start = std::chrono::steady_clock::now();
  const ChildExit reference =
      run_to_end({"train", config_, "runs_dir=" + reference_runs.string(), "--quiet"}, "reference");
  const double reference_s = seconds_since(reference_start);
  ASSERT_EQ(reference.exit_code, 0) << reference.output;

  const fs::path runs = root_ / "killed";
  const fs::path folder = runs / "small" / "seed0";
  KillMoments moments(kill_seed(), kCycles);
  int kills = 0;
  int resumed_after_checkpoint = 0;
  std::string kill_log;
  for (int start = 0;; ++start) {
    ASSERT_LT(start, 50) << "no end in sight:\n" << kill_log;
    // Killed before its first checkpoint, a run starts again (as a sweep restarts it).
    std::vector<std::string> words{"train", "--resume", folder.string(), "--quiet"};
    if (RunFolder(folder).has_checkpoint()) {
      ++resumed_after_checkpoint;
    } else {
      fs::remove_all(folder);
      words = {"train", config_, "runs_dir=" + runs.string(), "--quiet"};
    }
    const fs::path output = root_ / ("start" + std::to_string(start) + ".out");
    const pid_t pid = start_faulty_process(NSR_PROGRAM, words, output, {});
    ASSERT_GT(pid, 0);
    int status = 0;
    const std::string moment =
        kills < kKills
            ? moments.wait(
                  pid, [&] { return complete_rows(folder / "progress.csv"); }, status, 0.8)
            : "";
    if (moment.empty()) {
      if (kills >= kKills) ::waitpid(pid, &status, 0);
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(output);
      break;  // finished
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ++kills;
    kill_log += "killed " + moment + " (" + std::to_string(complete_rows(folder / "progress.csv")) +
                " rows)\n";
  }
  std::cout << kill_log << "(reference run " << reference_s << " s)\n";
  EXPECT_GE(kills, 3) << kill_log;
  EXPECT_GE(resumed_after_checkpoint, 1) << "never resumed from a checkpoint:\n" << kill_log;
  expect_same_run(reference_runs / "small" / "seed0", folder);
}

TEST_F(KillResumeTest, SweepKilledAtRandomMomentsFinishesWithTheUninterruptedRunsFiles) {
  const std::string seeds = "0-" + std::to_string(kSweepSeeds - 1);
  const fs::path reference_runs = root_ / "reference";
  const auto reference_start = std::chrono::steady_clock::now();
  const ChildExit reference = run_to_end(
      {"sweep", config_, "--seeds", seeds, "--jobs", "2", "runs_dir=" + reference_runs.string()},
      "reference");
  const double reference_s = seconds_since(reference_start);
  ASSERT_EQ(reference.exit_code, 0) << reference.output;

  const fs::path runs = root_ / "killed";
  const std::vector<std::string> words{
      "sweep", config_, "--seeds", seeds, "--jobs", "2", "runs_dir=" + runs.string()};
  KillMoments moments(kill_seed() + 1, kSweepSeeds * kCycles);
  // Rows of all the sweep's runs.
  const auto rows = [&] {
    int sum = 0;
    for (int seed = 0; seed < kSweepSeeds; ++seed)
      sum += complete_rows(runs / "small" / ("seed" + std::to_string(seed)) / "progress.csv");
    return sum;
  };
  int kills = 0;
  std::string kill_log;
  for (int start = 0;; ++start) {
    ASSERT_LT(start, 50) << "no end in sight:\n" << kill_log;
    const fs::path output = root_ / ("start" + std::to_string(start) + ".out");
    const pid_t pid = start_faulty_process(NSR_PROGRAM, words, output, {});
    ASSERT_GT(pid, 0);
    int status = 0;
    const std::string moment = kills < kKills ? moments.wait(pid, rows, status, 1.0) : "";
    if (moment.empty()) {
      if (kills >= kKills) ::waitpid(pid, &status, 0);
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(output);
      break;
    }
    ::kill(-pid, SIGKILL);  // the sweep and its runs: its own process group
    ::waitpid(pid, &status, 0);
    wait_for([&] { return ::kill(-pid, 0) != 0; }, 5.0);  // the runs gone too
    ++kills;
    kill_log += "killed " + moment + " (" + std::to_string(rows()) + " rows)\n";
  }
  std::cout << kill_log << "(reference sweep " << reference_s << " s)\n";
  EXPECT_GE(kills, 3) << kill_log;
  for (int seed = 0; seed < kSweepSeeds; ++seed)
    expect_same_run(reference_runs / "small" / ("seed" + std::to_string(seed)),
                    runs / "small" / ("seed" + std::to_string(seed)));
}

// A write killed half-way leaves its temporary file (io::AtomicFileWriter's
// ".<stem>.tmp-<pid>-<n><ext>"; before it, "<file>.tmp-<pid>" of an atomic write,
// "checkpoint.ckpt.tmp", a video encoder's ".partial" of an atomic write's file); a resume
// removes them, in the run folder and in videos/, and nothing else.
TEST_F(KillResumeTest, ResumeRemovesTheTemporaryFilesOfKilledWrites) {
  const fs::path runs = root_ / "runs";
  ASSERT_EQ(
      run_to_end({"train", config_, "runs_dir=" + runs.string(), "epochs=1", "--quiet"}, "first")
          .exit_code,
      0);
  const fs::path folder = runs / "small" / "seed0";
  fs::create_directories(folder / "videos");
  const std::vector<std::string> stale{
      ".progress.tmp-4242-0.csv", ".checkpoint.tmp-4242-3.ckpt", ".config.tmp-17-1.yaml",
      ".finished.tmp-17-2", "videos/.rl-video-episode-8.tmp-99-5.mp4",
      // the names of builds before io::AtomicFileWriter
      "progress.csv.tmp-4242", "checkpoint.ckpt.tmp", "config.yaml.tmp-17",
      "videos/rl-video-episode-8.mp4.tmp-99", "videos/rl-video-episode-8.mp4.tmp-99.partial"};
  const std::vector<std::string> kept{"notes.tmpl", "videos/my.tmp-video.mp4", "my.tmp-x",
                                      ".my.tmp-1.csv"};
  for (const std::string& file : stale) std::ofstream(folder / file) << "torn";
  for (const std::string& file : kept) std::ofstream(folder / file) << "mine";
  const ChildExit resumed =
      run_to_end({"train", "--resume", folder.string(), "epochs=2", "--quiet"}, "resumed");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  for (const std::string& file : stale) EXPECT_FALSE(fs::exists(folder / file)) << file;
  for (const std::string& file : kept) EXPECT_EQ(read_text(folder / file), "mine") << file;
}

}  // namespace
}  // namespace nsr::experiments
