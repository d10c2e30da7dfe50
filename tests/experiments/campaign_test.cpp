// Tests of experiments/campaign, campaign_collect and campaign_lock: reading a job list (and its
// one-line errors with file, line and key), planning its runs (profiles, overrides, the runs
// folder, conflicts), the state of each run, copying exactly the finished runs, the generated
// section of results/README.md, and the lock of a runs folder. No training runs here (run
// folders are written by hand); tests/experiments/campaign_command_test runs real campaigns.

#include "experiments/campaign.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/campaign_collect.h"
#include "experiments/campaign_lock.h"
#include "tests/experiments/child_process.h"
#include "tests/experiments/scratch_folder.h"
#include "tests/experiments/written_run_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;
using ::nsr::test_support::files_below;
using ::nsr::test_support::read_text;

// A scratch folder with a tiny config and a job list written by each test.
class CampaignTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = test_support::fresh_test_folder("nsr_campaign_test");
    std::ofstream(folder_ / "tiny.yaml") << "name: tiny\ntask: FetchReach\nmethod: nsr\n";
    std::ofstream(folder_ / "other.yaml") << "name: other\ntask: FetchPush\nmethod: none\n";
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Writes the job list `text` and returns its path.
  fs::path write_jobs(const std::string& text) {
    const fs::path file = folder_ / "campaign.yaml";
    std::ofstream(file) << text;
    return file;
  }
  // Loads the job list `text`, relative config paths taken from `project` (default: the scratch
  // folder).
  Campaign load(const std::string& text, const fs::path& project = {}) {
    return load_campaign(write_jobs(text), project.empty() ? folder_ : project);
  }
  // The error of loading and planning `text`, or "" when there is none.
  std::string error_of(const std::string& text) {
    try {
      plan_campaign(load(text), folder_ / "runs");
    } catch (const CampaignError& e) {
      return e.what();
    }
    return "";
  }

  fs::path folder_;  // the scratch folder
};

// ---------------------------------------------------------------------------------------------
// The job list
// ---------------------------------------------------------------------------------------------

TEST_F(CampaignTest, ReadsJobsWithProfilesOverridesAndReferences) {
  const Campaign campaign = load(
      "# two jobs\n"
      "jobs:\n"
      "  - figure: push_check\n"
      "    configs: [" +
          (folder_ / "tiny.yaml").string() + ", " + (folder_ / "other.yaml").string() +
          "]\n"
          "    profile: smoke\n"
          "    seeds: 0-2\n"
          "    overrides: {rollouts_per_worker: 2, epochs: 3}\n"
          "    reference: tianhongdai\n"
          "  - figure: fig3\n"
          "    profile: smoke\n"
          "    seeds: 4\n",
      NSR_PROJECT_DIR);
  ASSERT_EQ(campaign.jobs.size(), 2u);
  const CampaignJob& first = campaign.jobs[0];
  EXPECT_EQ(first.line, 3);
  EXPECT_EQ(first.figure, "push_check");
  EXPECT_EQ(first.configs, (std::vector<fs::path>{folder_ / "tiny.yaml", folder_ / "other.yaml"}));
  EXPECT_EQ(first.seeds, "0-2");
  EXPECT_EQ(first.reference, PublishedSource::kTianhongDai);
  // The profile's keys first (experiments/paper/profiles/smoke.yaml), then the job's.
  ASSERT_GE(first.overrides.size(), 3u);
  EXPECT_EQ(first.overrides.front(), "workers=1");
  EXPECT_EQ(first.overrides[first.overrides.size() - 2], "rollouts_per_worker=2");
  EXPECT_EQ(first.overrides.back(), "epochs=3");
  // No configs: the paper's figure folder (six configs of Figure 3), reference nsr.
  const CampaignJob& second = campaign.jobs[1];
  EXPECT_EQ(second.configs.size(), 6u);
  EXPECT_EQ(second.configs.front().filename(), "pick_and_place_ddpg_her.yaml");
  EXPECT_EQ(second.reference, PublishedSource::kNsr);
  const std::vector<CampaignFigure> figures = campaign_figures(campaign);
  ASSERT_EQ(figures.size(), 2u);
  EXPECT_EQ(figures[0].name, "push_check");
  EXPECT_EQ(figures[1].profile, "smoke");
}

TEST_F(CampaignTest, TheCommittedJobListLoadsAndPlans) {
  const fs::path file = fs::path(NSR_PROJECT_DIR) / "results" / "campaign.yaml";
  const Campaign campaign = load_campaign(file, NSR_PROJECT_DIR);
  const std::vector<PlannedJob> planned = plan_campaign(campaign, folder_ / "runs");
  ASSERT_FALSE(planned.empty());
  // The first job is the TianhongDai-protocol Push check: DDPG-HER, 8 x 2 rollouts, 20 epochs.
  const PlannedJob& check = planned.front();
  EXPECT_EQ(check.job.reference, PublishedSource::kTianhongDai);
  ASSERT_EQ(check.sweeps.size(), 1u);
  const ExperimentConfig& config = check.sweeps[0].points.at(0).config;
  EXPECT_EQ(config.task, "FetchPush");
  EXPECT_EQ(config.method, "none");
  EXPECT_EQ(config.workers, 8);
  EXPECT_EQ(config.rollouts_per_worker, 2);
  EXPECT_EQ(config.epochs, 20);
  EXPECT_EQ(check.sweeps[0].points.size(), 3u);
  for (const PlannedJob& plan : planned) EXPECT_NE(plan.job.profile, "smoke") << plan.job.figure;
}

TEST_F(CampaignTest, ErrorsNameTheFileLineAndKey) {
  const std::string file = (folder_ / "campaign.yaml").string();
  const std::string job = "jobs:\n  - figure: alpha\n    configs: tiny.yaml\n    profile: smoke\n";
  struct Case {
    std::string text;
    std::string message;  // the whole error after "FILE:"
  };
  const std::vector<Case> cases = {
      {"jobs: []\n", "1: key 'jobs': expected a list of jobs (- figure: ...)"},
      {"job:\n  - figure: a\n", "1: unknown key 'job' (the file has only 'jobs')"},
      {job + "    seeds: 1\n    seed: 2\n",
       "6: job 1: unknown key 'seed' (known: figure, configs, profile, seeds, overrides and "
       "reference)"},
      {job, "2: job 1: no 'seeds' (every job names a figure, profile and seeds)"},
      {job + "    seeds: 3-1\n",
       "5: job 1 (alpha): key 'seeds': the range '3-1' is reversed (write 1-3)"},
      {"jobs:\n  - figure: a/b\n    profile: smoke\n    seeds: 1\n",
       "2: job 1: key 'figure': 'a/b' is not a folder name (letters, digits, '_', '.', '+', '-')"},
      {"jobs:\n  - figure: alpha\n    configs: [nothere.yaml]\n    profile: smoke\n    seeds: 1\n",
       "3: job 1 (alpha): no config file or folder " + (folder_ / "nothere.yaml").string()},
      {"jobs:\n  - figure: nosuchfigure\n    profile: smoke\n    seeds: 1\n",
       "2: job 1 (nosuchfigure): no config file or folder " +
           (folder_ / "experiments/paper/nosuchfigure").string()},
      {"jobs:\n  - figure: alpha\n    configs: tiny.yaml\n    profile: huge\n    seeds: 1\n",
       "4: job 1 (alpha): key 'profile': unknown profile 'huge' (known: paper, quick and smoke)"},
      {job + "    seeds: 1\n    reference: mujoco\n",
       "6: job 1 (alpha): key 'reference': expected nsr, tianhongdai or none, got 'mujoco'"},
      {job + "    seeds: 1\n    overrides: {seed: 3}\n",
       "6: job 1 (alpha): overrides: 'seed' is set by the campaign (use 'seeds')"},
      {job + "    seeds: 1\n    overrides: [epochs=3]\n",
       "6: job 1 (alpha): key 'overrides': expected a map of config keys (epochs: 20)"},
      {job + "    seeds: 1\n    overrides: {epochs: 0}\n",
       "2: job 1 (alpha): override 'epochs=0': key 'epochs': must be >= 1, got 0"},
      {job + "    seeds: 1\n    overrides: {epoch: 3}\n",
       "2: job 1 (alpha): override 'epoch=3': unknown key 'epoch' (did you mean 'epochs'?)"},
      {job + "    seeds: 1\n  - figure: alpha\n    configs: tiny.yaml\n    profile: quick\n"
             "    seeds: 2\n",
       "6: figure 'alpha': profile quick, but the job at line 2 has smoke (one figure, one "
       "profile: name the figure apart)"},
      {job + "    seeds: 1\n  - figure: alpha\n    configs: tiny.yaml\n    profile: smoke\n"
             "    seeds: 1\n    overrides: {epochs: 7}\n",
       "6: the run " + (folder_ / "runs" / "alpha" / "tiny" / "seed1").string() +
           " is also the job's at line 2, with other epochs (give one of them another figure "
           "name)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string error = error_of(c.text);
    EXPECT_EQ(error, file + ":" + c.message);
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
  // The same run listed twice with the same settings is fine (it runs once).
  EXPECT_EQ(error_of(job + "    seeds: 0-1\n  - figure: alpha\n    configs: tiny.yaml\n"
                           "    profile: smoke\n    seeds: 1-2\n"),
            "");
  try {
    load_campaign(folder_ / "missing.yaml", folder_);
    ADD_FAILURE() << "no error";
  } catch (const CampaignError& e) {
    EXPECT_EQ(std::string(e.what()),
              (folder_ / "missing.yaml").string() + ": cannot read the job list");
  }
}

// ---------------------------------------------------------------------------------------------
// The runs
// ---------------------------------------------------------------------------------------------

TEST_F(CampaignTest, PlansOneSweepPerConfigIntoTheRunsFolder) {
  const std::vector<PlannedJob> planned =
      plan_campaign(load("jobs:\n  - figure: alpha\n    configs: [tiny.yaml, other.yaml]\n"
                         "    profile: smoke\n    seeds: 3,5\n    overrides: {epochs: 2}\n"),
                    folder_ / "runs");
  ASSERT_EQ(planned.size(), 1u);
  ASSERT_EQ(planned[0].sweeps.size(), 2u);
  const CampaignSweep& sweep = planned[0].sweeps[1];
  EXPECT_EQ(sweep.config, folder_ / "other.yaml");
  EXPECT_EQ(sweep.seeds, "3,5");
  EXPECT_EQ(sweep.overrides.back(), "runs_dir=\"" + (folder_ / "runs" / "alpha").string() + "\"");
  ASSERT_EQ(sweep.points.size(), 2u);
  EXPECT_EQ(sweep.points[1].folder, folder_ / "runs" / "alpha" / "other" / "seed5");
  EXPECT_EQ(sweep.points[1].config.epochs, 2);       // the job's override
  EXPECT_EQ(sweep.points[1].config.batch_size, 32);  // the profile's
  EXPECT_EQ(sweep.points[1].config.task, "FetchPush");
}

TEST_F(CampaignTest, RunStatesFollowTheRunFolders) {
  const std::vector<PlannedJob> planned =
      plan_campaign(load("jobs:\n  - figure: alpha\n    configs: tiny.yaml\n    profile: smoke\n"
                         "    seeds: 0-2\n    overrides: {epochs: 5, cycles_per_epoch: 2}\n"),
                    folder_ / "runs");
  const std::vector<SweepPoint>& points = planned[0].sweeps[0].points;
  test_support::WrittenRun run{points[0].config, {0.1, 0.2, 0.3, 0.4, 0.5}};
  test_support::write_run_folder(points[0].folder, run);
  run.config = points[1].config;
  run.success = {0.1, 0.2};
  run.finished = false;
  test_support::write_run_folder(points[1].folder, run);

  const CampaignRunStatus finished = campaign_run_status(points[0]);
  EXPECT_EQ(finished.state, CampaignRunState::kFinished);
  EXPECT_EQ(finished.epochs_done, 5);
  EXPECT_EQ(finished.epochs, 5);
  EXPECT_DOUBLE_EQ(finished.time_total_s.value_or(-1), 100.0);  // 10 cycles x 10 s
  const CampaignRunStatus running = campaign_run_status(points[1]);
  EXPECT_EQ(running.state, CampaignRunState::kInProgress);
  EXPECT_EQ(running.epochs_done, 2);
  const CampaignRunStatus fresh = campaign_run_status(points[2]);
  EXPECT_EQ(fresh.state, CampaignRunState::kNotStarted);
  EXPECT_FALSE(fresh.time_total_s);
}

// ---------------------------------------------------------------------------------------------
// Collect
// ---------------------------------------------------------------------------------------------

TEST_F(CampaignTest, CollectCopiesExactlyTheFinishedRunsAndNothingElse) {
  const std::vector<PlannedJob> planned = plan_campaign(
      load("jobs:\n  - figure: alpha\n    configs: [tiny.yaml, other.yaml]\n"
           "    profile: smoke\n    seeds: 0-1\n"
           "  - figure: beta\n    configs: tiny.yaml\n    profile: smoke\n    seeds: 0\n"),
      folder_ / "runs");
  // alpha: tiny seed0 finished, tiny seed1 unfinished, other seed0 finished, other seed1 none;
  // beta: tiny seed0 finished.
  const auto write = [](const SweepPoint& point, bool finished) {
    test_support::WrittenRun run{point.config, {0.5}};
    run.finished = finished;
    test_support::write_run_folder(point.folder, run);
  };
  write(planned[0].sweeps[0].points[0], true);
  write(planned[0].sweeps[0].points[1], false);
  write(planned[0].sweeps[1].points[0], true);
  write(planned[1].sweeps[0].points[0], true);
  const fs::path results = folder_ / "results";
  // A run collected on an earlier machine stays.
  fs::create_directories(results / "alpha" / "old" / "seed9");
  std::ofstream(results / "alpha" / "old" / "seed9" / "progress.csv") << "kept\n";

  const std::vector<CollectedRun> collected = collect_finished_runs(planned, results);
  ASSERT_EQ(collected.size(), 3u);
  for (const CollectedRun& run : collected) EXPECT_TRUE(run.changed) << run.to;
  EXPECT_EQ(collected[0].to, results / "alpha" / "tiny" / "seed0");
  EXPECT_EQ(
      files_below(results),
      (std::set<std::string>{"alpha/old/seed9/progress.csv", "alpha/tiny/seed0/config.yaml",
                             "alpha/tiny/seed0/metadata.yaml", "alpha/tiny/seed0/progress.csv",
                             "alpha/tiny/seed0/train_log_tail.txt", "alpha/other/seed0/config.yaml",
                             "alpha/other/seed0/metadata.yaml", "alpha/other/seed0/progress.csv",
                             "alpha/other/seed0/train_log_tail.txt", "beta/tiny/seed0/config.yaml",
                             "beta/tiny/seed0/metadata.yaml", "beta/tiny/seed0/progress.csv",
                             "beta/tiny/seed0/train_log_tail.txt"}));
  const fs::path from = planned[0].sweeps[0].points[0].folder;
  const fs::path to = results / "alpha" / "tiny" / "seed0";
  for (const std::string name : {"progress.csv", "config.yaml", "metadata.yaml"})
    EXPECT_EQ(read_text(to / name), read_text(from / name)) << name;
  std::string tail;
  for (int i = 11; i <= 30; ++i) tail += "log line " + std::to_string(i) + "\n";
  EXPECT_EQ(read_text(to / "train_log_tail.txt"), tail);

  // Again: nothing changes; the unfinished run, once finished, is collected too.
  for (const CollectedRun& run : collect_finished_runs(planned, results))
    EXPECT_FALSE(run.changed) << run.to;
  std::ofstream(planned[0].sweeps[0].points[1].folder / "finished") << "finished\n";
  EXPECT_EQ(collect_finished_runs(planned, results).size(), 4u);
  EXPECT_TRUE(fs::exists(results / "alpha" / "tiny" / "seed1" / "progress.csv"));
}

TEST(CampaignCollectTest, LastLinesKeepsTheTail) {
  EXPECT_EQ(last_lines("a\nb\nc\n", 2), "b\nc\n");
  EXPECT_EQ(last_lines("a\nb\nc", 2), "b\nc\n");
  EXPECT_EQ(last_lines("a\nb\n", 5), "a\nb\n");
  EXPECT_EQ(last_lines("", 5), "");
  EXPECT_EQ(last_lines("a\n", 0), "");
}

TEST(CampaignCollectTest, GeneratedSectionReplacesOnlyWhatLiesBetweenTheMarkers) {
  const std::string begin = std::string(kGeneratedBegin) + "\n";
  const std::string end = std::string(kGeneratedEnd) + "\n";
  // No markers: appended after the text.
  EXPECT_EQ(with_generated_section("# Results\nhand-written\n", "tables", "R"),
            "# Results\nhand-written\n\n" + begin + "tables\n" + end);
  EXPECT_EQ(with_generated_section("", "tables\n", "R"), begin + "tables\n" + end);
  // Markers: the text around them stays.
  const std::string readme = "# Results\nbefore\n" + begin + "old tables\n" + end + "after\n";
  EXPECT_EQ(with_generated_section(readme, "new tables\n", "R"),
            "# Results\nbefore\n" + begin + "new tables\n" + end + "after\n");
  // One marker alone is an error naming the file.
  try {
    with_generated_section("x\n" + begin, "t", "results/README.md");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("results/README.md: the generated section's markers", 0),
              0u)
        << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// The lock
// ---------------------------------------------------------------------------------------------

TEST_F(CampaignTest, OneCampaignAtATimePerRunsFolder) {
  const fs::path runs = folder_ / "runs";
  EXPECT_FALSE(campaign_lock_holder(runs));
  {
    const CampaignLock lock(runs);
    EXPECT_EQ(campaign_lock_holder(runs), std::to_string(getpid()));
    try {
      const CampaignLock second(runs);
      ADD_FAILURE() << "a second lock";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("is held by the campaign with pid " +
                                           std::to_string(getpid())),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(campaign_lock_holder(runs));  // released with the object
  const CampaignLock again(runs);
}

}  // namespace
}  // namespace nsr::experiments
