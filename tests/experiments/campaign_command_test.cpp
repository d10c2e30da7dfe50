// `nsr campaign run|status|collect` end to end on smoke-profile runs (the real nsr as child
// processes): a campaign killed with SIGKILL part-way has its run stopped at a checkpoint, its
// status shows finished, in-progress and unstarted runs, collect copies exactly the finished
// runs, a second start skips the finished run, resumes the stopped one and runs the rest, and
// the tables in README.md are recomputed from the copied CSVs (edited after the runs folder is
// gone, they change). On a new machine, the runs results/ holds whole from this simulator are
// not run again. Also: one campaign per runs folder, the runs folder from
// NSR_CAMPAIGN_DIR, and the job list's errors.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "experiments/campaign_collect.h"
#include "experiments/campaign_lock.h"
#include "experiments/progress_log.h"
#include "experiments/run_folder.h"
#include "tests/experiments/child_process.h"
#include "tests/experiments/run_in_process.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;
using ::nsr::test_support::files_below;
using ::nsr::test_support::read_text;
using ::nsr::test_support::wait_for;
using test_support::run;
using test_support::RunResult;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// The line of `text` that starts with `start` ("" when none).
std::string line_starting(const std::string& text, const std::string& start) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind(start, 0) == 0) return line;
  return "";
}

// The success rates in a progress.csv, one per evaluated row.
std::vector<double> success_rates(const fs::path& progress) {
  std::vector<double> rates;
  for (const experiments::ProgressRow& row : experiments::ProgressLog::read(progress))
    if (row.success_rate) rates.push_back(*row.success_rate);
  return rates;
}

// `value` with two decimals, as the tables write it.
std::string two_decimals(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

// ---------------------------------------------------------------------------------------------
// The fixture: a scratch folder with a tiny config and a two-job list
// ---------------------------------------------------------------------------------------------

class CampaignCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = nsr::test_support::fresh_test_folder("nsr_campaign_command_test");
    std::ofstream(folder_ / "tiny.yaml") << "name: tiny\ntask: FetchReach\nmethod: nsr\n";
    // alpha: 2 runs of 6 epochs of 2 cycles with 16 rollouts each (about 0.3 s a cycle), a
    // checkpoint every epoch; beta: 1 short run.
    jobs_ = folder_ / "campaign.yaml";
    std::ofstream(jobs_) << "jobs:\n"
                         << "  - figure: alpha\n"
                         << "    configs: " << (folder_ / "tiny.yaml").string() << "\n"
                         << "    profile: smoke\n"
                         << "    seeds: 0-1\n"
                         << "    overrides: {epochs: 6, rollouts_per_worker: 16, "
                            "evaluation_episodes: 1}\n"
                         << "  - figure: beta\n"
                         << "    configs: [" << (folder_ / "tiny.yaml").string() << "]\n"
                         << "    profile: smoke\n"
                         << "    seeds: 0\n"
                         << "    reference: none\n";
    runs_ = folder_ / "runs";
    results_ = folder_ / "results";
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Runs `nsr campaign ACTION` on the job list in-process.
  RunResult campaign(const std::string& action) const {
    std::vector<std::string> args{"campaign", action, jobs_.string(), "--runs-dir", runs_.string()};
    if (action == "run") args.insert(args.end(), {"--program", NSR_PROGRAM});
    if (action == "collect") args.insert(args.end(), {"--results-dir", results_.string()});
    return run(args);
  }

  // Starts `nsr campaign run` as a child process (its own process group, as `setsid`), its
  // output going to `output`; returns its pid.
  pid_t start_campaign_process(const fs::path& output) const {
    return ::nsr::test_support::start_process(
        NSR_PROGRAM, {"campaign", "run", jobs_.string(), "--runs-dir", runs_.string()}, output);
  }

  // <runs>/<figure>/tiny/seed<seed>.
  fs::path run_folder(const std::string& figure, int seed) const {
    return runs_ / figure / "tiny" / ("seed" + std::to_string(seed));
  }

  fs::path folder_;   // the scratch folder
  fs::path jobs_;     // the job list
  fs::path runs_;     // the campaign's runs folder
  fs::path results_;  // where collect copies to
};

// ---------------------------------------------------------------------------------------------
// A killed campaign, resumed and collected
// ---------------------------------------------------------------------------------------------

TEST_F(CampaignCommandTest, KilledCampaignResumesAndCollectsExactlyTheFinishedRuns) {
  const fs::path first = run_folder("alpha", 0);
  const fs::path second = run_folder("alpha", 1);
  const experiments::RunFolder second_run(second);

  // Started as in the background, killed with SIGKILL once the first run is finished and the
  // second has a checkpoint but is not done.
  const fs::path output = folder_ / "campaign.out";
  const pid_t pid = start_campaign_process(output);
  ASSERT_GT(pid, 0);
  const bool caught = wait_for(
      [&] {
        return experiments::RunFolder(first).finished() && second_run.has_checkpoint() &&
               read_text(second / "progress.csv").size() > 0;
      },
      60.0);
  kill(pid, SIGKILL);  // the campaign only, not its run
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(caught) << read_text(output);
  // Its run got SIGINT from the kernel: it checkpoints, stops and lets the lock go.
  ASSERT_TRUE(wait_for([&] { return !experiments::campaign_lock_holder(runs_); }, 30.0))
      << read_text(second / "train.log");
  ASSERT_FALSE(second_run.finished()) << "the run ended before the kill: make it longer";
  EXPECT_NE(read_text(second / "train.log").find("stopped at cycle"), std::string::npos)
      << read_text(second / "train.log");

  // Status: finished, in progress, not started.
  const RunResult state = campaign("status");
  ASSERT_EQ(state.exit_code, 0) << state.err;
  EXPECT_NE(state.out.find("runs in " + runs_.string() + ": not running"), std::string::npos)
      << state.out;
  EXPECT_NE(state.out.find("job 1/2: alpha (profile smoke, seeds 0-1): 1 finished, 1 in "
                           "progress, 0 not started"),
            std::string::npos)
      << state.out;
  EXPECT_NE(state.out.find("  finished     alpha/tiny/seed0  6 of 6 epochs, "), std::string::npos)
      << state.out;
  EXPECT_NE(state.out.find("  in progress  alpha/tiny/seed1  "), std::string::npos) << state.out;
  EXPECT_NE(state.out.find("  not started  beta/tiny/seed0"), std::string::npos) << state.out;
  EXPECT_NE(state.out.find("total: 3 runs: 1 finished, 1 in progress, 1 not started"),
            std::string::npos)
      << state.out;

  // Collect now: only the finished run, no checkpoint, figures and README for alpha.
  const RunResult early = campaign("collect");
  ASSERT_EQ(early.exit_code, 0) << early.out << early.err;
  const std::set<std::string> run_files{"config.yaml", "metadata.yaml", "progress.csv",
                                        "train_log_tail.txt"};
  std::set<std::string> expected{"README.md"};
  for (const std::string& file : run_files) expected.insert("alpha/tiny/seed0/" + file);
  for (const std::string file : {"alpha.png", "alpha.svg", "alpha.csv", "alpha_time.png",
                                 "alpha_time.svg", "alpha_time.csv"})
    expected.insert("alpha/" + file);
  EXPECT_EQ(files_below(results_), expected);
  EXPECT_EQ(read_text(results_ / "alpha/tiny/seed0/progress.csv"),
            read_text(first / "progress.csv"));
  std::string readme = read_text(results_ / "README.md");
  EXPECT_NE(readme.find("### beta\n\nCollected: 0 runs (the job list has 1 run). Profile `smoke`; "
                        "reference: none.\n\nNo finished run collected yet."),
            std::string::npos)
      << readme;
  EXPECT_NE(readme.find("Collected: 1 run (the job list has 2 runs)."), std::string::npos)
      << readme;

  // Started again: the finished run is skipped, the stopped one resumed, beta run.
  const RunResult again = campaign("run");
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("3 runs (1 finished)"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("] skipped   " + first.string()), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("] resumed   " + second.string()), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("] started   " + run_folder("beta", 0).string()), std::string::npos)
      << again.out;
  EXPECT_NE(again.out.find("nsr campaign: done: 3 of 3 runs finished"), std::string::npos)
      << again.out;
  EXPECT_NE(read_text(second / "train.log").find("resumed at cycle"), std::string::npos);
  const std::vector<experiments::ProgressRow> rows =
      experiments::ProgressLog::read(second / "progress.csv");
  ASSERT_EQ(rows.size(), 12u);  // every cycle once
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i].cycle, std::int64_t(i));

  // Collect again: every run, nothing of the runs folder but the four files each.
  const RunResult late = campaign("collect");
  ASSERT_EQ(late.exit_code, 0) << late.out << late.err;
  EXPECT_NE(late.out.find("nsr campaign: 3 finished runs, 2 new or changed"), std::string::npos)
      << late.out;
  for (const std::string& file : run_files) {
    expected.insert("alpha/tiny/seed1/" + file);
    expected.insert("beta/tiny/seed0/" + file);
  }
  for (const std::string file :
       {"beta.png", "beta.svg", "beta.csv", "beta_time.png", "beta_time.svg", "beta_time.csv"})
    expected.insert("beta/" + file);
  EXPECT_EQ(files_below(results_), expected);

  // The table's last row of alpha is the IQM (two seeds: the mean) of the copied CSVs.
  const auto last_success = [&](int seed) {
    return success_rates(results_ / "alpha/tiny" / ("seed" + std::to_string(seed)) / "progress.csv")
        .back();
  };
  readme = read_text(results_ / "README.md");
  const std::string row = line_starting(readme, "| FetchReach | nsr | 6 | 2 | ");
  EXPECT_EQ(row.rfind("| FetchReach | nsr | 6 | 2 | " +
                          two_decimals((last_success(0) + last_success(1)) / 2) + " | [",
                      0),
            0u)
      << readme;

  // A new machine: the runs folder is gone, the copies stay. Edited, they change the tables.
  fs::remove_all(runs_);
  for (const int seed : {0, 1}) {
    const fs::path progress =
        results_ / "alpha/tiny" / ("seed" + std::to_string(seed)) / "progress.csv";
    std::vector<experiments::ProgressRow> edited = experiments::ProgressLog::read(progress);
    std::string text = experiments::ProgressLog::header() + "\n";
    for (experiments::ProgressRow& r : edited) {
      if (r.success_rate) r.success_rate = 1.0;
      text += experiments::ProgressLog::format_row(r) + "\n";
    }
    std::ofstream(progress) << text;
  }
  const RunResult recomputed = campaign("collect");
  ASSERT_EQ(recomputed.exit_code, 0) << recomputed.out << recomputed.err;
  EXPECT_NE(recomputed.out.find("nsr campaign: 0 finished runs"), std::string::npos);
  readme = read_text(results_ / "README.md");
  EXPECT_EQ(line_starting(readme, "| FetchReach | nsr | 6 | 2 | "),
            "| FetchReach | nsr | 6 | 2 | 1.00 | [1.00, 1.00] | – | – |")
      << readme;
  EXPECT_NE(line_starting(readme, "| FetchReach | nsr | 2 | ").find("| epoch 1 ("),
            std::string::npos)
      << readme;  // the IQM is 1 from the first epoch on: both milestones at epoch 1
  EXPECT_EQ(files_below(results_), expected);  // nothing lost
}

// ---------------------------------------------------------------------------------------------
// A new machine: the runs folder is empty, results/ holds what earlier machines finished
// ---------------------------------------------------------------------------------------------

TEST_F(CampaignCommandTest, RunsInResultsFromThisSimulatorAreNotRunAgain) {
  // Only the short job (beta), run and collected.
  std::ofstream(jobs_) << "jobs:\n"
                       << "  - figure: beta\n"
                       << "    configs: [" << (folder_ / "tiny.yaml").string() << "]\n"
                       << "    profile: smoke\n"
                       << "    seeds: 0-1\n"
                       << "    reference: none\n";
  ASSERT_EQ(campaign("run").exit_code, 0);
  ASSERT_EQ(campaign("collect").exit_code, 0);
  const fs::path collected = results_ / "beta" / "tiny" / "seed0";
  ASSERT_TRUE(fs::exists(collected / "metadata.yaml"));
  const std::string progress_before = read_text(collected / "progress.csv");

  // A new machine (no runs folder); seed 1's copy is made incomplete (its last row dropped).
  fs::remove_all(runs_);
  const fs::path incomplete = results_ / "beta" / "tiny" / "seed1" / "progress.csv";
  std::string rows = read_text(incomplete);
  rows.erase(rows.rfind('\n', rows.size() - 2) + 1);
  std::ofstream(incomplete, std::ios::trunc) << rows;

  const std::vector<std::string> where{jobs_.string(), "--runs-dir", runs_.string(),
                                       "--results-dir", results_.string()};
  std::vector<std::string> status_args{"campaign", "status"};
  status_args.insert(status_args.end(), where.begin(), where.end());
  RunResult state = run(status_args);
  ASSERT_EQ(state.exit_code, 0) << state.err;
  EXPECT_NE(state.out.find("  in results   beta/tiny/seed0  (results/, this simulator)"),
            std::string::npos)
      << state.out;
  EXPECT_NE(state.out.find("  not started  beta/tiny/seed1"), std::string::npos) << state.out;
  EXPECT_NE(state.out.find("total: 2 runs: 0 finished, 0 in progress, 1 not started, 1 in "
                           "results"),
            std::string::npos)
      << state.out;

  std::vector<std::string> run_args{"campaign", "run"};
  run_args.insert(run_args.end(), where.begin(), where.end());
  run_args.insert(run_args.end(), {"--program", NSR_PROGRAM});
  RunResult ran = run(run_args);
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  EXPECT_NE(ran.out.find("nsr campaign: beta/tiny/seed0: in results/ from this simulator"),
            std::string::npos)
      << ran.out;
  EXPECT_FALSE(fs::exists(run_folder("beta", 0)));  // not run again
  EXPECT_TRUE(experiments::RunFolder(run_folder("beta", 1)).finished());
  EXPECT_EQ(read_text(collected / "progress.csv"), progress_before);  // untouched

  // A copy made with another simulator does not count: that run runs again.
  fs::remove_all(runs_);
  std::string metadata = read_text(collected / "metadata.yaml");
  const std::size_t line = metadata.find("simulator: ");
  ASSERT_NE(line, std::string::npos);
  metadata.replace(line, metadata.find('\n', line) - line, "simulator: \"0123456789abcdef\"");
  std::ofstream(collected / "metadata.yaml", std::ios::trunc) << metadata;
  ran = run(run_args);
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  EXPECT_TRUE(experiments::RunFolder(run_folder("beta", 0)).finished());
}

// ---------------------------------------------------------------------------------------------
// Smaller things
// ---------------------------------------------------------------------------------------------

TEST_F(CampaignCommandTest, OneCampaignPerRunsFolderAndTheFolderFromTheEnvironment) {
  {
    const experiments::CampaignLock lock(runs_);
    const RunResult refused = campaign("run");
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_NE(refused.err.find("nsr campaign: error: " + runs_.string() +
                               "/campaign.lock is held by the campaign with pid " +
                               std::to_string(getpid())),
              std::string::npos)
        << refused.err;
    EXPECT_FALSE(fs::exists(runs_ / "alpha"));  // nothing ran
    const RunResult state =
        run({"campaign", "status", jobs_.string(), "--runs-dir", runs_.string()});
    EXPECT_NE(state.out.find(": running (pid " + std::to_string(getpid()) + ")"), std::string::npos)
        << state.out;
  }
  setenv("NSR_CAMPAIGN_DIR", (folder_ / "from_env").string().c_str(), 1);
  const RunResult state = run({"campaign", "status", jobs_.string()});
  unsetenv("NSR_CAMPAIGN_DIR");
  ASSERT_EQ(state.exit_code, 0) << state.err;
  EXPECT_NE(state.out.find("runs in " + (folder_ / "from_env").string() + ": not running"),
            std::string::npos)
      << state.out;
  EXPECT_NE(state.out.find("total: 3 runs: 0 finished, 0 in progress, 3 not started"),
            std::string::npos)
      << state.out;
}

TEST_F(CampaignCommandTest, BadJobListsAndCommandLinesAreOneLineErrors) {
  RunResult result =
      run({"campaign", "run", jobs_.string(), "--jobs", "0", "--runs-dir", runs_.string()});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err, "nsr campaign: error: --jobs: expected at least 1, got 0\n");
  EXPECT_FALSE(fs::exists(runs_));
  std::ofstream(jobs_) << "jobs:\n  - figure: alpha\n    profile: smoke\n    seeds: 1\n"
                       << "    overrides: {epochs: 0}\n";
  result = campaign("status");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err, "nsr campaign: error: " + jobs_.string() +
                            ":2: job 1 (alpha): no config file or folder " +
                            (fs::path(NSR_PROJECT_DIR) / "experiments/paper/alpha").string() +
                            "\n");
  result = run({"campaign", "run", (folder_ / "missing.yaml").string()});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err, "nsr campaign: error: " + (folder_ / "missing.yaml").string() +
                            ": cannot read the job list\n");
  result = run({"campaign"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err.rfind("nsr campaign: error: ", 0), 0u) << result.err;
}

}  // namespace
}  // namespace nsr::cli
