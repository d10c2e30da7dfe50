// Tests of render/video_encoder: MP4/H.264 episode videos that decode with FFmpeg's libraries
// to the frames, rate and size written, bit-exact output, and the errors for bad sizes and paths.

#include "render/video_encoder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/atomic_file_writer.h"

namespace nsr::render {
namespace {

using ::testing::HasSubstr;

constexpr int kWidth = 640;            // the episode videos' size
constexpr int kHeight = 480;           // the episode videos' size
constexpr int kFramesPerEpisode = 51;  // the Fetch episodes' 50 steps plus the first state

// A frame of a gradient moving right and down with `index`, and a square moving across it.
Image gradient_frame(int index, int width = kWidth, int height = kHeight) {
  Image frame(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* pixel = frame.pixel(x, y);
      const bool in_square = x >= index * 8 && x < index * 8 + 64 && y >= 200 && y < 264;
      pixel[0] = static_cast<std::uint8_t>((x + 4 * index) * 255 / (width + 400));
      pixel[1] = static_cast<std::uint8_t>((y + 4 * index) * 255 / (height + 400));
      pixel[2] = in_square ? 255 : static_cast<std::uint8_t>(index * 5);
    }
  }
  return frame;
}

// A fresh scratch folder for one test, removed at its end.
class VideoEncoderTest : public ::testing::Test {
 protected:
  // Makes the folder, named after the test.
  void SetUp() override {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = std::filesystem::temp_directory_path() /
              ("nsr_video_encoder_test_" + std::string(test->name()));
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  // Removes the folder.
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // The path of `name` in the scratch folder.
  std::string file(const std::string& name) const { return (folder_ / name).string(); }

  std::filesystem::path folder_;  // this test's scratch folder
};

// Writes `episodes` episodes of gradient frames to `path`.
void write_episodes(const std::string& path, int episodes) {
  VideoEncoder encoder(path, kWidth, kHeight, 25);
  for (int episode = 0; episode < episodes; ++episode) {
    for (int step = 0; step < kFramesPerEpisode; ++step) encoder.add_frame(gradient_frame(step));
  }
  encoder.finish();
}

// The bytes of the file at `path`.
std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(VideoEncoderTest, TwoEpisodesDecodeTo102FramesAt25FpsAnd640x480) {
  const std::string path = file("episodes.mp4");
  write_episodes(path, 2);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder_),
                          std::filesystem::directory_iterator()),
            1);  // the video only, no temporary file
  const VideoInfo info = probe_video(path);
  EXPECT_EQ(info.frame_count, 2 * kFramesPerEpisode);
  EXPECT_DOUBLE_EQ(info.fps, 25.0);
  EXPECT_EQ(info.width, kWidth);
  EXPECT_EQ(info.height, kHeight);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.pixel_format, "yuv420p");
}

TEST_F(VideoEncoderTest, UsesLibx264) {
  VideoEncoder encoder(file("encoder.mp4"), kWidth, kHeight);
  EXPECT_EQ(encoder.encoder_name(), "libx264");
}

TEST_F(VideoEncoderTest, SameFramesGiveIdenticalBytes) {
  write_episodes(file("first.mp4"), 2);
  write_episodes(file("second.mp4"), 2);
  const std::vector<char> first = read_bytes(file("first.mp4"));
  ASSERT_FALSE(first.empty());
  EXPECT_TRUE(first == read_bytes(file("second.mp4")));
}

TEST_F(VideoEncoderTest, OddSizeIsRejected) {
  const std::string path = file("odd.mp4");
  try {
    VideoEncoder encoder(path, 641, 480);
    FAIL() << "no error for a 641x480 video";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("641x480"));
    EXPECT_THAT(e.what(), HasSubstr("even"));
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
  EXPECT_THROW(VideoEncoder(path, 640, 479), std::runtime_error);
  EXPECT_THROW(VideoEncoder(path, 0, 480), std::runtime_error);
  EXPECT_TRUE(std::filesystem::is_empty(folder_));
}

TEST_F(VideoEncoderTest, WrongFrameSizeIsRejectedAndLeavesNothing) {
  const std::string path = file("wrong.mp4");
  {
    VideoEncoder encoder(path, kWidth, kHeight);
    encoder.add_frame(gradient_frame(0));
    try {
      encoder.add_frame(gradient_frame(1, 320, 240));
      FAIL() << "no error for a 320x240 frame";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("320x240"));
      EXPECT_THAT(e.what(), HasSubstr("640x480"));
    }
  }
  EXPECT_TRUE(std::filesystem::is_empty(folder_));
}

TEST_F(VideoEncoderTest, MissingFolderGivesAClearErrorAndLeavesNothing) {
  const std::string path = file("missing/video.mp4");
  try {
    VideoEncoder encoder(path, kWidth, kHeight);
    FAIL() << "no error for a path in a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("No such file or directory"));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  EXPECT_TRUE(std::filesystem::is_empty(folder_));
}

TEST_F(VideoEncoderTest, UnfinishedVideoLeavesNothing) {
  const std::string path = file("unfinished.mp4");
  {
    VideoEncoder encoder(path, kWidth, kHeight);
    for (int step = 0; step < 5; ++step) encoder.add_frame(gradient_frame(step));
    EXPECT_FALSE(std::filesystem::exists(path));  // only its temporary file so far
    EXPECT_FALSE(std::filesystem::is_empty(folder_));
  }
  EXPECT_TRUE(std::filesystem::is_empty(folder_));
}

TEST_F(VideoEncoderTest, WithTheCallersWriterTheVideoAppearsAtCommit) {
  const std::string path = file("committed.mp4");
  io::AtomicFileWriter video(path);
  {
    VideoEncoder encoder(video, kWidth, kHeight);
    for (int step = 0; step < 5; ++step) encoder.add_frame(gradient_frame(step));
    encoder.finish();
  }
  EXPECT_FALSE(std::filesystem::exists(path));  // finished, not committed yet
  EXPECT_EQ(probe_video(video.temporary_path().string()).frame_count, 5);
  video.commit();
  EXPECT_EQ(probe_video(path).frame_count, 5);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder_),
                          std::filesystem::directory_iterator()),
            1);
}

TEST_F(VideoEncoderTest, ErrorsNameTheVideoNotTheTemporaryFile) {
  const std::string path = file("named.mp4");
  io::AtomicFileWriter video(path);
  VideoEncoder encoder(video, kWidth, kHeight);
  try {
    encoder.add_frame(gradient_frame(0, 320, 240));
    FAIL() << "no error for a 320x240 frame";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'" + path + "'"));
    EXPECT_EQ(std::string(e.what()).find(video.temporary_path().filename().string()),
              std::string::npos);
  }
}

TEST_F(VideoEncoderTest, FinishTwiceIsAnError) {
  VideoEncoder encoder(file("twice.mp4"), kWidth, kHeight);
  encoder.add_frame(gradient_frame(0));
  encoder.finish();
  EXPECT_THROW(encoder.finish(), std::runtime_error);
  EXPECT_THROW(encoder.add_frame(gradient_frame(1)), std::runtime_error);
  EXPECT_EQ(probe_video(file("twice.mp4")).frame_count, 1);
}

TEST_F(VideoEncoderTest, ProbeOfAMissingFileNamesIt) {
  const std::string path = file("absent.mp4");
  try {
    probe_video(path);
    FAIL() << "no error for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
}

TEST_F(VideoEncoderTest, EncodeTimeOfOneEpisode) {
  std::vector<Image> frames;
  for (int step = 0; step < kFramesPerEpisode; ++step) frames.push_back(gradient_frame(step));
  const auto start = std::chrono::steady_clock::now();
  VideoEncoder encoder(file("timed.mp4"), kWidth, kHeight);
  for (const Image& frame : frames) encoder.add_frame(frame);
  encoder.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ timing   ] one 51-frame 640x480 episode encoded in %.3f s\n", seconds);
  EXPECT_EQ(probe_video(file("timed.mp4")).frame_count, kFramesPerEpisode);
}

}  // namespace
}  // namespace nsr::render
