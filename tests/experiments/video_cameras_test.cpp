// Tests of experiments/video_cameras: camera lists as typed (order kept, blanks ignored,
// unknown, empty and repeated names are one-line errors) and each camera's video file.

#include "experiments/video_cameras.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace nsr::experiments {
namespace {

using Names = std::vector<std::string>;

// The message of parse_camera_list(text) ("no error" if none).
std::string error_of(const std::string& text) {
  try {
    parse_camera_list(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(VideoCameras, ListsKeepTheirOrder) {
  EXPECT_EQ(parse_camera_list("default"), Names{"default"});
  EXPECT_EQ(parse_camera_list("top,default"), (Names{"top", "default"}));
  EXPECT_EQ(parse_camera_list(" side , front,top "), (Names{"side", "front", "top"}));
}

TEST(VideoCameras, BadListsAreOneLineErrors) {
  EXPECT_EQ(error_of("moon"), "unknown camera 'moon' (known: default, front, side, top)");
  EXPECT_EQ(error_of("default,Top"), "unknown camera 'Top' (known: default, front, side, top)");
  EXPECT_EQ(error_of("top,default,top"), "camera 'top' listed twice");
  EXPECT_EQ(error_of("default,"), "empty camera name in 'default,'");
  EXPECT_EQ(error_of(",top"), "empty camera name in ',top'");
  EXPECT_EQ(error_of(""), "names no camera");
  EXPECT_EQ(error_of("  "), "names no camera");
}

TEST(VideoCameras, TheFirstCameraGetsThePathTheOthersTheirName) {
  EXPECT_EQ(camera_video_paths("out/F.mp4", {"default", "top", "side"}),
            (Names{"out/F.mp4", "out/F-top.mp4", "out/F-side.mp4"}));
  EXPECT_EQ(camera_video_paths("runs/x/videos/rl-video-episode-2.mp4", {"top", "default"}),
            (Names{"runs/x/videos/rl-video-episode-2.mp4",
                   "runs/x/videos/rl-video-episode-2-default.mp4"}));
  EXPECT_EQ(camera_video_paths("F", {"default", "front"}), (Names{"F", "F-front"}));
  EXPECT_EQ(camera_video_paths("a.b/c.d.mp4", {"front"}), Names{"a.b/c.d.mp4"});
  EXPECT_EQ(camera_video_paths("a.b/c.d.mp4", {"front", "top"}),
            (Names{"a.b/c.d.mp4", "a.b/c.d-top.mp4"}));
}

}  // namespace
}  // namespace nsr::experiments
