// `nsr render`: episodes rendered off-screen and encoded; the video decodes (FFmpeg) to
// episodes x 51 frames at 25 fps and the requested size. Bad values are one-line errors.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "render/video_encoder.h"
#include "tests/experiments/run_in_process.h"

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
