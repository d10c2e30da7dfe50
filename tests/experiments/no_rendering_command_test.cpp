// A build without rendering (configured with -DNSR_WITH_RENDER=OFF; this test is built only
// there): `nsr snapshot` and `nsr render` are listed by `nsr --help` and refuse in one line
// whatever their arguments, writing nothing; `nsr --version` says "rendering: no"; a config that
// asks for evaluation videos is refused in one line naming the key before anything is written,
// by `nsr train`, `nsr train --resume` and `nsr sweep` (and trains once the key is 0).

#include "experiments/cli/no_rendering_command.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "experiments/rendering.h"
#include "tests/experiments/child_process.h"
#include "tests/experiments/run_in_process.h"
#include "tests/experiments/scratch_folder.h"

static_assert(!nsr::experiments::kRenderingBuilt,
              "built only without rendering (tests/experiments)");

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;
using test_support::run;
using test_support::RunResult;

// The line of every refused command, after "nsr <command>: error: ".
constexpr const char* kReason =
    "this build has no rendering (configured with -DNSR_WITH_RENDER=OFF); reconfigure with "
    "-DNSR_WITH_RENDER=ON to make images and videos";

// A fresh temporary folder per test, removed afterwards.
class NoRenderingCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = nsr::test_support::fresh_test_folder("nsr_no_rendering_command_test");
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Writes a file in the folder and returns its path.
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(folder_ / name) << text;
    return (folder_ / name).string();
  }
  // A tiny FetchReach config of one epoch of 2 cycles, with `extra` lines appended.
  std::string tiny_config(const std::string& extra = "") {
    return write("tiny.yaml", "name: tiny\ntask: FetchReach\nmethod: nsr\nruns_dir: " +
                                  (folder_ / "runs").string() +
                                  "\nepochs: 1\ncycles_per_epoch: 2\nupdates_per_cycle: 2\n"
                                  "batch_size: 32\nhidden_size: 16\nrnd_hidden_size: 8\n"
                                  "buffer_size: 2000\nevaluation_episodes: 1\n" +
                                  extra);
  }
  fs::path run_folder() const { return folder_ / "runs" / "tiny" / "seed0"; }

  // The text of every file below `folder`, by relative path.
  static std::map<std::string, std::string> files_of(const fs::path& folder) {
    std::map<std::string, std::string> files;
    for (const std::string& file : ::nsr::test_support::files_below(folder))
      files[file] = ::nsr::test_support::read_text(folder / file);
    return files;
  }

  fs::path folder_;
};

// Checks that `result` is the refusal of `command`: exit status 1, that one line on the error
// stream, nothing on the output stream.
void expect_refused(const RunResult& result, const std::string& command) {
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(result.err, "nsr " + command + ": error: " + kReason + "\n");
  EXPECT_TRUE(result.out.empty()) << result.out;
}

// ---------------------------------------------------------------------------------------------
// The commands
// ---------------------------------------------------------------------------------------------

TEST_F(NoRenderingCommandTest, SnapshotRefusesInOneLineWhateverItsArguments) {
  const fs::path picture = folder_ / "scene.png";
  expect_refused(run({"snapshot", "--env", "FetchPush", "--out", picture.string()}), "snapshot");
  expect_refused(run({"snapshot"}), "snapshot");  // not "--env is required"
  expect_refused(run({"snapshot", "--bogus", "x"}), "snapshot");
  EXPECT_TRUE(::nsr::test_support::files_below(folder_).empty());
}

TEST_F(NoRenderingCommandTest, RenderRefusesInOneLineWhateverItsArguments) {
  const fs::path video = folder_ / "push.mp4";
  expect_refused(run({"render", "--env", "FetchPush", "--policy", "scripted", "--caption",
                      "--camera", "default,top", "--out", video.string()}),
                 "render");
  expect_refused(run({"render", (folder_ / "runs" / "x").string(), "--out", video.string()}),
                 "render");
  expect_refused(run({"render"}), "render");
  EXPECT_TRUE(::nsr::test_support::files_below(folder_).empty());
}

// The real program: the same line, exit status 1.
TEST_F(NoRenderingCommandTest, TheProgramPrintsTheOneLineAndExitsOne) {
  const fs::path output = folder_ / "output.txt";
  const pid_t pid = ::nsr::test_support::start_process(
      NSR_PROGRAM, {"snapshot", "--env", "FetchPush", "--out", (folder_ / "a.png").string()},
      output);
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_EQ(::nsr::test_support::read_text(output),
            std::string("nsr snapshot: error: ") + kReason + "\n");
  EXPECT_FALSE(fs::exists(folder_ / "a.png"));
}

TEST_F(NoRenderingCommandTest, HelpListsTheCommandsAsNotInThisBuild) {
  const RunResult help = run({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("snapshot"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("Render the first frame of an episode of a task to a PNG (not in this "
                          "build: configured with -DNSR_WITH_RENDER=OFF)"),
            std::string::npos)
      << help.out;
  EXPECT_NE(help.out.find("to an MP4 video (not in this build"), std::string::npos) << help.out;
  for (const char* command : {"snapshot", "render"}) {
    const RunResult own = run({command, "--help"});
    EXPECT_EQ(own.exit_code, 0) << own.err;
    EXPECT_NE(own.out.find("(not in this build: configured with -DNSR_WITH_RENDER=OFF)"),
              std::string::npos)
        << own.out;
  }
}

TEST_F(NoRenderingCommandTest, VersionSaysNoRendering) {
  const RunResult version = run({"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_TRUE(version.out.ends_with(", rendering: no\n")) << version.out;
}

// ---------------------------------------------------------------------------------------------
// Configs that ask for videos
// ---------------------------------------------------------------------------------------------

// The refusal of `video_every_epochs: N` in `file`.
std::string video_refusal(const std::string& command, const std::string& file, int epochs) {
  return "nsr " + command + ": error: " + file +
         ": key 'video_every_epochs': " + std::to_string(epochs) +
         " asks for evaluation videos, but this build has no rendering (configured with "
         "-DNSR_WITH_RENDER=OFF); set video_every_epochs: 0 to train without videos, or "
         "reconfigure with -DNSR_WITH_RENDER=ON\n";
}

TEST_F(NoRenderingCommandTest, TrainingThatAsksForVideosIsRefusedBeforeAnythingIsWritten) {
  const std::string config = write(
      "videos.yaml", "base: " + tiny_config() + "\nvideo_every_epochs: 2\nvideo_camera: top\n");
  const RunResult refused = run({"train", config, "--quiet"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err, video_refusal("train", config, 2));
  EXPECT_FALSE(fs::exists(folder_ / "runs"));
  // An override asking for them too.
  const std::string plain = tiny_config();  // (the base of videos.yaml)
  const RunResult overridden = run({"train", plain, "video_every_epochs=1", "--quiet"});
  EXPECT_EQ(overridden.err, video_refusal("train", plain, 1));
  EXPECT_FALSE(fs::exists(folder_ / "runs"));
  // Without videos the config trains (its other video keys are fine).
  const RunResult trained = run({"train", config, "video_every_epochs=0", "--quiet"});
  EXPECT_EQ(trained.exit_code, 0) << trained.err;
  EXPECT_TRUE(fs::exists(run_folder() / "finished"));
  EXPECT_FALSE(fs::exists(run_folder() / "videos"));
}

// A run folder whose config asks for videos (e.g. started by a build with rendering): its resume
// is refused, changing nothing, until an override turns the videos off.
TEST_F(NoRenderingCommandTest, ResumeOfARunThatAsksForVideosIsRefusedUntilTheyAreOff) {
  ASSERT_EQ(run({"train", tiny_config(), "--quiet"}).exit_code, 0);
  const fs::path config = run_folder() / "config.yaml";
  std::string text = ::nsr::test_support::read_text(config);
  const std::string key = "\nvideo_every_epochs: 0\n";
  ASSERT_NE(text.find(key), std::string::npos) << text;
  text.replace(text.find(key), key.size(), "\nvideo_every_epochs: 1\n");
  std::ofstream(config) << text;
  const auto before = files_of(run_folder());

  const RunResult refused = run({"train", "--resume", run_folder().string(), "epochs=2"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err, video_refusal("train", config.string(), 1));
  EXPECT_EQ(files_of(run_folder()), before);

  const RunResult resumed = run(
      {"train", "--resume", run_folder().string(), "epochs=2", "video_every_epochs=0", "--quiet"});
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(::nsr::test_support::read_text(config).find(key), std::string::npos);
}

TEST_F(NoRenderingCommandTest, SweepThatAsksForVideosIsRefusedBeforeAnyRunStarts) {
  const std::string config = tiny_config("video_every_epochs: 1\n");
  const RunResult refused =
      run({"sweep", config, "--seeds", "0-1", "--program", NSR_PROGRAM, "--jobs", "2"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err, video_refusal("sweep", config, 1));
  EXPECT_FALSE(fs::exists(folder_ / "runs"));

  // A grid point asking for them: the point is named.
  const std::string plain = tiny_config();
  const RunResult point = run({"sweep", plain, "--seeds", "0", "--set", "video_every_epochs=0,3",
                               "--program", NSR_PROGRAM});
  EXPECT_EQ(point.exit_code, 2);
  EXPECT_EQ(point.err.rfind("nsr sweep: error: grid point seed=0 video_every_epochs=3 ", 0), 0u)
      << point.err;
  EXPECT_NE(point.err.find("key 'video_every_epochs': 3 asks for evaluation videos"),
            std::string::npos)
      << point.err;
  EXPECT_EQ(std::count(point.err.begin(), point.err.end(), '\n'), 1) << point.err;
  EXPECT_FALSE(fs::exists(folder_ / "runs"));
}

}  // namespace
}  // namespace nsr::cli
