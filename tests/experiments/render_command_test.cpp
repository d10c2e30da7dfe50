// `nsr render`: episodes rendered off-screen and encoded; the video decodes (FFmpeg) to
// episodes x 51 frames at 25 fps and the requested size; --caption changes the video; a camera
// list writes one video per camera (F.mp4, F-<camera>.mp4). Bad values are one-line errors.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "render/video_encoder.h"
#include "tests/experiments/run_in_process.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::cli {
namespace {

namespace fs = std::filesystem;

TEST(RenderCommand, ScriptedEpisodesMakeAVideoOf51FramesEach) {
  const fs::path video =
      fs::temp_directory_path() / ("nsr_render_test_" + std::to_string(getpid()) + ".mp4");
  const auto result = test_support::run({"render", "--env", "FetchPickAndPlace", "--episodes", "2",
                                         "--size", "320x240", "--out", video.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("2 episodes, 102 frames"), std::string::npos) << result.out;
  const render::VideoInfo info = render::probe_video(video.string());
  EXPECT_EQ(info.frame_count, 2 * 51);
  EXPECT_DOUBLE_EQ(info.fps, 25.0);
  EXPECT_EQ(info.width, 320);
  EXPECT_EQ(info.height, 240);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.pixel_format, "yuv420p");
  fs::remove(video);
}

// The bytes of a file.
std::string contents(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), {});
}

// A scratch folder per test, removed afterwards.
class RenderCommandTest : public ::testing::Test {
 protected:
  // Makes the folder, named after the test.
  void SetUp() override { folder_ = nsr::test_support::fresh_test_folder("nsr_render_test"); }
  // Removes the folder.
  void TearDown() override { fs::remove_all(folder_); }

  // Runs `nsr render` of one scripted FetchPush episode at 64x48 with `extra` arguments.
  test_support::RunResult render(const std::string& out, const std::vector<std::string>& extra) {
    std::vector<std::string> args{
        "render", "--env", "FetchPush", "--size", "64x48", "--out", (folder_ / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return test_support::run(args);
  }

  fs::path folder_;  // this test's files
};

// (The caption changes the frames only inside its box: tests/experiments/episode_video_test.)
TEST_F(RenderCommandTest, CaptionChangesTheVideo) {
  const auto plain = render("plain.mp4", {});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto captioned = render("captioned.mp4", {"--caption"});
  ASSERT_EQ(captioned.exit_code, 0) << captioned.err;
  EXPECT_EQ(render::probe_video((folder_ / "captioned.mp4").string()).frame_count, 51);
  EXPECT_NE(contents(folder_ / "plain.mp4"), contents(folder_ / "captioned.mp4"));
  // The same command again: the same bytes.
  ASSERT_EQ(render("again.mp4", {"--caption"}).exit_code, 0);
  EXPECT_EQ(contents(folder_ / "again.mp4"), contents(folder_ / "captioned.mp4"));
}

TEST_F(RenderCommandTest, ACameraListWritesOneVideoPerCamera) {
  const auto result = render("episode.mp4", {"--camera", "default,top", "--caption"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const fs::path first = folder_ / "episode.mp4";
  const fs::path second = folder_ / "episode-top.mp4";
  EXPECT_NE(result.out.find("wrote " + first.string() + ", " + second.string() +
                            " (1 episodes, 51 frames each"),
            std::string::npos)
      << result.out;
  for (const fs::path& video : {first, second}) {
    const render::VideoInfo info = render::probe_video(video.string());
    EXPECT_EQ(info.frame_count, 51) << video;
    EXPECT_EQ(info.width, 64) << video;
    EXPECT_EQ(info.height, 48) << video;
  }
  EXPECT_NE(contents(first), contents(second));
  // The first camera's video is the one a single-camera run writes.
  ASSERT_EQ(render("alone.mp4", {"--caption"}).exit_code, 0);
  EXPECT_EQ(contents(folder_ / "alone.mp4"), contents(first));
  // Nothing else (no temporary file) is left.
  EXPECT_EQ(std::distance(fs::directory_iterator(folder_), fs::directory_iterator()), 3);
}

TEST_F(RenderCommandTest, BadCameraListsAreOneLineErrorsNamingTheFlag) {
  for (const char* cameras : {"default,moon", "top,top", "default,", ""}) {
    const auto result = render("episode.mp4", {"--camera", cameras});
    EXPECT_EQ(result.exit_code, 2) << cameras;
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_NE(result.err.find("--camera: "), std::string::npos) << result.err;
    EXPECT_TRUE(fs::is_empty(folder_)) << cameras;
  }
  EXPECT_NE(render("episode.mp4", {"--camera", "top,top"}).err.find("camera 'top' listed twice"),
            std::string::npos);
}

TEST(RenderCommand, BadValuesAreOneLineErrors) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"render", "--env", "FetchPush", "--size", "321x240", "--out",
                                 "x.mp4"},
        std::vector<std::string>{"render", "--env", "FetchPush", "--camera", "moon", "--out",
                                 "x.mp4"},
        std::vector<std::string>{"render", "--env", "FetchPush", "--policy", "smart", "--out",
                                 "x.mp4"},
        std::vector<std::string>{"render", "--out", "x.mp4"}}) {
    const auto result = test_support::run(args);
    EXPECT_EQ(result.exit_code, 2) << args[3];
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_FALSE(fs::exists("x.mp4"));
  }
}

}  // namespace
}  // namespace nsr::cli
