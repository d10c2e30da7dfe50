// `nsr train`, `nsr eval` end to end on tiny FetchReach runs: the run folder's files, config
// errors with file and line, refusing to overwrite a run, resuming (also after Ctrl-C) without
// duplicated or missing progress rows, and the evaluation of a checkpoint.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>

#include "experiments/experiment_config.h"
#include "experiments/progress_log.h"
#include "experiments/rendering.h"
#include "experiments/tensorboard_writer.h"
#include "sim/simulator_fingerprint.h"
#include "tests/experiments/child_process.h"
#include "tests/experiments/run_in_process.h"
#include "tests/experiments/scratch_folder.h"

#if NSR_WITH_RENDER
#include "render/video_encoder.h"
#endif

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;
using nsr::test_support::read_text;
using test_support::run;

// A fresh temporary folder per test, removed afterwards.
class TrainCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = nsr::test_support::fresh_test_folder("nsr_train_command_test");
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Writes a file in the folder and returns its path.
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(folder_ / name) << text;
    return (folder_ / name).string();
  }
  // A tiny FetchReach config: `epochs` epochs of 2 cycles of 2 small updates.
  std::string tiny_config(int epochs) {
    return write("tiny.yaml", "name: tiny\ntask: FetchReach\nmethod: nsr\nruns_dir: " +
                                  (folder_ / "runs").string() +
                                  "\nepochs: " + std::to_string(epochs) +
                                  "\ncycles_per_epoch: 2\nupdates_per_cycle: 2\nbatch_size: 32\n"
                                  "hidden_size: 16\nrnd_hidden_size: 8\nbuffer_size: 2000\n"
                                  "evaluation_episodes: 1\n");
  }
  fs::path run_folder() const { return folder_ / "runs" / "tiny" / "seed0"; }

  fs::path folder_;
};

// The global cycle column of a progress.csv, in order.
std::vector<std::int64_t> cycles_of(const fs::path& progress) {
  std::vector<std::int64_t> cycles;
  for (const auto& row : experiments::ProgressLog::read(progress)) cycles.push_back(row.cycle);
  return cycles;
}

// 0, 1, ..., n - 1.
std::vector<std::int64_t> first_cycles(int n) {
  std::vector<std::int64_t> cycles;
  for (int i = 0; i < n; ++i) cycles.push_back(i);
  return cycles;
}

TEST_F(TrainCommandTest, ARunWritesItsFolder) {
  const auto result = run({"train", tiny_config(2)});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("FetchReach, method nsr"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("run finished"), std::string::npos) << result.out;
  for (const char* file :
       {"config.yaml", "metadata.yaml", "progress.csv", "checkpoint.ckpt", "train.log", "finished"})
    EXPECT_TRUE(fs::exists(run_folder() / file)) << file;
  EXPECT_EQ(cycles_of(run_folder() / "progress.csv"), first_cycles(4));
  // The metadata names the project's commit, whether the tree was dirty, and the CPU.
  std::ifstream metadata(run_folder() / "metadata.yaml");
  const std::string text((std::istreambuf_iterator<char>(metadata)), {});
  EXPECT_NE(text.find("git_commit: "), std::string::npos);
  EXPECT_NE(text.find("git_dirty: "), std::string::npos);
  EXPECT_NE(text.find("cpu: "), std::string::npos);  // the CPU model, for the results' wall-clock
  // TensorBoard has the same success rates as progress.csv.
  int success_scalars = 0;
  for (const auto& scalar : experiments::read_tensorboard_scalars(run_folder() / "tensorboard"))
    if (scalar.tag == "success_rate") ++success_scalars;
  EXPECT_EQ(success_scalars, 2);  // after each epoch
  // The resolved config loads back and names every key.
  const auto config = experiments::load_experiment_config((run_folder() / "config.yaml").string());
  EXPECT_EQ(config.epochs, 2);
  EXPECT_EQ(config.task, "FetchReach");

  // A second start does not touch the run.
  const auto again = run({"train", tiny_config(2)});
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.err.find("already holds a run"), std::string::npos) << again.err;
  EXPECT_EQ(cycles_of(run_folder() / "progress.csv"), first_cycles(4));

  // nsr eval of the checkpoint.
  const auto evaluation =
      run({"eval", (run_folder() / "checkpoint.ckpt").string(), "--episodes", "3"});
  ASSERT_EQ(evaluation.exit_code, 0) << evaluation.err;
  EXPECT_EQ(evaluation.out.rfind("success_rate: ", 0), 0u) << evaluation.out;

  // A finished run can be extended: more epochs continue from its checkpoint.
  const auto extended = run({"train", "--resume", run_folder().string(), "epochs=3"});
  ASSERT_EQ(extended.exit_code, 0) << extended.err;
  EXPECT_EQ(cycles_of(run_folder() / "progress.csv"), first_cycles(6));
}

// A diverging learner (critic_lr 1e8: the losses overflow within the first cycle) stops the run
// with one line naming the epoch, cycle, update and the loss, exit status 1: no finished
// marker, no checkpoint of the bad state and no progress row of the bad cycle. Run again, it
// stops at the same update with the same line (the run is deterministic).
TEST_F(TrainCommandTest, DivergingRunStopsWithOneLineAndWritesNothingBad) {
  const std::string config = tiny_config(2);
  auto result = run({"train", config, "critic_lr=1e8", "actor_lr=1e8", "--quiet"});
  EXPECT_EQ(result.exit_code, 1);
  const std::string prefix = "nsr train: error: epoch 0, cycle 0, update ";
  EXPECT_EQ(result.err.rfind(prefix, 0), 0u) << result.err;
  EXPECT_NE(result.err.find(" loss is "), std::string::npos) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_FALSE(fs::exists(run_folder() / "finished"));
  EXPECT_FALSE(fs::exists(run_folder() / "checkpoint.ckpt"));
  EXPECT_TRUE(cycles_of(run_folder() / "progress.csv").empty());
  fs::remove_all(run_folder());
  const auto again = run({"train", config, "critic_lr=1e8", "actor_lr=1e8", "--quiet"});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(again.err, result.err);
}

// A run that diverges after a good checkpoint (here: a finished run extended by an epoch with
// learning rates of 1e8) stops without touching the checkpoint or the progress rows before it
// and without a finished marker; resumed as it is, it stops at the same cycle with the same
// line; resumed with smaller learning rates, it continues from the last good checkpoint.
TEST_F(TrainCommandTest, DivergedRunResumesWithSmallerLearningRates) {
  ASSERT_EQ(run({"train", tiny_config(1), "--quiet"}).exit_code, 0);
  const fs::path checkpoint = run_folder() / "checkpoint.ckpt";
  const auto bytes = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string good = bytes(checkpoint);
  const auto diverged = run({"train", "--resume", run_folder().string(), "epochs=2",
                             "critic_lr=1e8", "actor_lr=1e8", "--quiet"});
  EXPECT_EQ(diverged.exit_code, 1);
  EXPECT_EQ(diverged.err.rfind("nsr train: error: epoch 1, cycle 0, update ", 0), 0u)
      << diverged.err;
  EXPECT_EQ(std::count(diverged.err.begin(), diverged.err.end(), '\n'), 1) << diverged.err;
  EXPECT_EQ(bytes(checkpoint), good);
  EXPECT_EQ(cycles_of(run_folder() / "progress.csv"), first_cycles(2));
  EXPECT_FALSE(fs::exists(run_folder() / "finished"));
  const auto again = run({"train", "--resume", run_folder().string(), "--quiet"});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(again.err, diverged.err);
  EXPECT_EQ(bytes(checkpoint), good);
  const auto smaller = run(
      {"train", "--resume", run_folder().string(), "critic_lr=0.001", "actor_lr=0.001", "--quiet"});
  EXPECT_EQ(smaller.exit_code, 0) << smaller.err;
  EXPECT_EQ(cycles_of(run_folder() / "progress.csv"), first_cycles(4));
  EXPECT_TRUE(fs::exists(run_folder() / "finished"));
}

TEST_F(TrainCommandTest, ConfigErrorsNameFileAndLine) {
  const std::string bad = write("bad.yaml", "task: FetchReach\nepoch: 3\n");
  auto result = run({"train", bad});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err,
            "nsr train: error: " + bad + ":2: unknown key 'epoch' (did you mean 'epochs'?)\n");
  const std::string wrong_type = write("type.yaml", "task: FetchReach\nworkers: two\n");
  result = run({"train", wrong_type});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find(wrong_type + ":2: key 'workers': expected an integer"),
            std::string::npos)
      << result.err;
  result = run({"train", tiny_config(1), "workers=0"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("override 'workers=0'"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(run_folder()));  // nothing ran
}

TEST_F(TrainCommandTest, CtrlCStopsAfterACheckpointAndResumeContinues) {
  const std::string config = tiny_config(6);
  // Ctrl-C once the first rows are written.
  std::atomic<bool> done{false};
  std::thread interrupter([&] {
    const fs::path progress = run_folder() / "progress.csv";
    while (!done.load()) {
      std::error_code error;
      if (fs::exists(progress, error) && fs::file_size(progress, error) > 200) {
        kill(getpid(), SIGINT);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const auto stopped = run({"train", config});
  done.store(true);
  interrupter.join();
  ASSERT_EQ(stopped.exit_code, 130) << stopped.out << stopped.err;
  EXPECT_NE(stopped.err.find("nsr train --resume"), std::string::npos) << stopped.err;
  EXPECT_FALSE(fs::exists(run_folder() / "finished"));
  const std::size_t rows_at_stop = cycles_of(run_folder() / "progress.csv").size();
  EXPECT_LT(rows_at_stop, 12u);

  const auto resumed = run({"train", "--resume", run_folder().string()});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(cycles_of(run_folder() / "progress.csv"), first_cycles(12));
  std::ifstream log(run_folder() / "train.log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("stopped at cycle"), std::string::npos) << text;
  EXPECT_NE(text.find("resumed at cycle"), std::string::npos) << text;
}

// A run killed after its last cycle's checkpoint but before its finished marker: the resume
// has no cycle left to run and writes the marker, with the last evaluation from progress.csv
// (it once said "last success -1.000", none).
TEST_F(TrainCommandTest, ResumeOfARunKilledBeforeItsFinishedMarkerWritesTheSameMarker) {
  const std::string config = tiny_config(2);
  const auto finished = run({"train", config});
  ASSERT_EQ(finished.exit_code, 0) << finished.err;
  const std::string marker = read_text(run_folder() / "finished");
  ASSERT_EQ(marker.find("last success -1"), std::string::npos) << marker;
  fs::remove(run_folder() / "finished");

  const auto resumed = run({"train", "--resume", run_folder().string()});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(read_text(run_folder() / "finished"), marker);
}

// A bad camera list is a config error naming the file and line (also in a build without
// rendering, which checks the camera names as well).
TEST_F(TrainCommandTest, BadVideoCameraListIsAConfigErrorWithFileAndLine) {
  tiny_config(1);
  const std::string bad = write("bad.yaml", "base: tiny.yaml\nvideo_camera: top,side,top\n");
  const auto failed = run({"train", bad});
  EXPECT_EQ(failed.exit_code, 2);
  EXPECT_EQ(failed.err,
            "nsr train: error: " + bad + ":2: key 'video_camera': camera 'top' listed twice\n");
  EXPECT_FALSE(fs::exists(folder_ / "runs"));
}

// The videos: only in a build with rendering (one without refuses them,
// no_rendering_command_test).
#if NSR_WITH_RENDER

// nsr render of a run folder: its policy's episode as a video.
TEST_F(TrainCommandTest, RenderOfARunFolderIsItsPolicysEpisode) {
  ASSERT_EQ(run({"train", tiny_config(1), "--quiet"}).exit_code, 0);
  const fs::path video = folder_ / "policy.mp4";
  const auto rendered =
      run({"render", run_folder().string(), "--size", "160x120", "--out", video.string()});
  ASSERT_EQ(rendered.exit_code, 0) << rendered.err;
  EXPECT_EQ(render::probe_video(video.string()).frame_count, 51);
}

// Evaluation videos on the config's schedule, with Gymnasium's RecordVideo names; a failing
// video stops training unless video_required is false.
TEST_F(TrainCommandTest, EvaluationVideosOnTheSchedule) {
  const auto result = run({"train", tiny_config(2), "video_every_epochs=1", "video_episodes=2"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::vector<fs::path> videos;
  for (const auto& entry : fs::directory_iterator(run_folder() / "videos"))
    videos.push_back(entry.path());
  std::sort(videos.begin(), videos.end());
  ASSERT_EQ(videos.size(), 2u);
  EXPECT_EQ(videos[0].filename(), "rl-video-episode-2.mp4");  // after 2 training episodes
  EXPECT_EQ(videos[1].filename(), "rl-video-episode-4.mp4");
  const render::VideoInfo info = render::probe_video(videos[0].string());
  EXPECT_EQ(info.frame_count, 2 * 51);
  EXPECT_EQ(info.width, 640);
  EXPECT_EQ(info.height, 480);

  // A file where the videos folder would be: the video cannot be written.
  fs::remove_all(folder_ / "runs");
  fs::create_directories(run_folder());
  std::ofstream(run_folder() / "videos") << "not a folder";
  const std::string config = tiny_config(1);
  // (the run folder must be new: only the blocking file is there)
  const auto failed = run({"train", config, "video_every_epochs=1"});
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_NE(failed.err.find("video_required: false"), std::string::npos) << failed.err;
  fs::remove_all(folder_ / "runs");
  fs::create_directories(run_folder());
  std::ofstream(run_folder() / "videos") << "not a folder";
  const auto tolerated = run({"train", config, "video_every_epochs=1", "video_required=false"});
  EXPECT_EQ(tolerated.exit_code, 0) << tolerated.err;
  std::ifstream log(run_folder() / "train.log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("warning: no video"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(run_folder() / "finished"));
}

// A camera list: one simulation, one video per camera (the first with Gymnasium's name, the
// others with "-<camera>"), captioned.
TEST_F(TrainCommandTest, EvaluationVideosOfSeveralCamerasWithCaptions) {
  const auto result = run({"train", tiny_config(1), "video_every_epochs=1",
                           "video_camera=top,default", "video_caption=true"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::vector<std::string> videos;
  for (const auto& entry : fs::directory_iterator(run_folder() / "videos"))
    videos.push_back(entry.path().filename().string());
  std::sort(videos.begin(), videos.end());
  EXPECT_EQ(videos,
            (std::vector<std::string>{"rl-video-episode-2-default.mp4", "rl-video-episode-2.mp4"}));
  for (const std::string& video : videos)
    EXPECT_EQ(render::probe_video((run_folder() / "videos" / video).string()).frame_count, 51);
  std::ifstream log(run_folder() / "train.log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("rl-video-episode-2.mp4, " +
                      (run_folder() / "videos" / "rl-video-episode-2-default.mp4").string() +
                      ": 1 episodes"),
            std::string::npos)
      << text;
}

#endif  // NSR_WITH_RENDER

// A run resumes only with the simulator it was made with (metadata.yaml's fingerprint), unless
// --any-simulator says so.
TEST_F(TrainCommandTest, ResumeRefusesAnotherSimulatorBuild) {
  const std::string config = tiny_config(1);
  ASSERT_EQ(run({"train", config}).exit_code, 0);
  const fs::path metadata = run_folder() / "metadata.yaml";
  std::ifstream in(metadata);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string own = "simulator: \"" + sim::default_simulator_fingerprint() + "\"";
  ASSERT_NE(text.find(own), std::string::npos) << text;
  text.replace(text.find(own), own.size(), "simulator: \"0000000000000000\"");
  std::ofstream(metadata) << text;
  fs::remove(run_folder() / "finished");
  const std::string checkpoint_before = [&] {
    std::ifstream file(run_folder() / "checkpoint.ckpt", std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(file)), {});
  }();

  const auto refused = run({"train", "--resume", run_folder().string(), "epochs=2"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("made with simulator 0000000000000000, this build's is " +
                             sim::default_simulator_fingerprint()),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  std::ifstream after(run_folder() / "checkpoint.ckpt", std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(after)), {}), checkpoint_before);

  const auto resumed =
      run({"train", "--resume", run_folder().string(), "--any-simulator", "epochs=2"});
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_TRUE(fs::exists(run_folder() / "finished"));
  EXPECT_EQ(run({"train", config, "--any-simulator"}).exit_code, 2);  // only with --resume
}

TEST_F(TrainCommandTest, ResumeNeedsARunFolder) {
  const auto result = run({"train", "--resume", (folder_ / "nowhere").string()});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("not a run folder"), std::string::npos) << result.err;
}

}  // namespace
}  // namespace nsr::cli
