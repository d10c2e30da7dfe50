// Tests of experiments/episode_video: the caption changes frames only inside its box and shows
// the frame's task, episode, step and success; several cameras see one simulation (one policy
// call per step, each camera's frames equal to a run with that camera alone); one MP4 per
// camera, named after it; bad camera lists and failures leave no file and keep earlier videos.

#include "experiments/episode_video.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/caption.h"
#include "render/image.h"
#include "render/video_encoder.h"
#include "sim/fetch_env.h"
#include "sim/scripted_policy.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kSeed = 7;     // the episodes' seed
constexpr int kFramesPerEpisode = 51;  // the state after reset and 50 steps

// A FetchReach env with its scripted policy, and a scratch folder.
class EpisodeVideoTest : public ::testing::Test {
 protected:
  // Makes the env, the policy and the folder.
  void SetUp() override {
    env_ = sim::make_fetch_env("FetchReach");
    scripted_ = sim::make_scripted_policy(env_->config().kind);
    folder_ = nsr::test_support::fresh_test_folder("nsr_episode_video_test");
  }
  // Removes the folder.
  void TearDown() override { fs::remove_all(folder_); }

  // The scripted policy, counting its calls.
  VideoPolicy policy() {
    return [this](const rl::GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action) {
      ++policy_calls_;
      action = scripted_->act(observation);
    };
  }
  // Restarts the scripted policy (record_episode_video's on_reset).
  std::function<void()> on_reset() {
    return [this] { scripted_->reset(); };
  }
  // Every frame of one episode with `settings`, in the order the sink got them.
  std::vector<std::pair<VideoFrame, render::Image>> frames(const VideoSettings& settings) {
    std::vector<std::pair<VideoFrame, render::Image>> all;
    render_episode_frames(
        *env_, policy(), 1, kSeed, std::nullopt, settings,
        [&](const VideoFrame& frame, const render::Image& image) {
          all.emplace_back(frame, image);
        },
        on_reset());
    return all;
  }
  // The names of the files in the folder.
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder_))
      names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  std::unique_ptr<sim::FetchEnv> env_;
  std::unique_ptr<sim::ScriptedPolicy> scripted_;
  int policy_calls_ = 0;
  fs::path folder_;
};

// Small frames keep the tests fast.
VideoSettings small_settings() {
  VideoSettings settings;
  settings.width = 64;
  settings.height = 48;
  return settings;
}

TEST(VideoCaption, ShowsTaskEpisodeStepAndSuccess) {
  std::string caption;
  format_video_caption("FetchPush", 3, 17, false, caption);
  EXPECT_EQ(caption, "FetchPush  episode 3  t 17  success 0");
  caption.reserve(128);
  const char* const storage = caption.data();
  format_video_caption("FetchPickAndPlaceDense", 0, 50, true, caption);
  EXPECT_EQ(caption, "FetchPickAndPlaceDense  episode 0  t 50  success 1");
  EXPECT_EQ(caption.data(), storage);  // the capacity is reused: no allocation per frame
}

TEST_F(EpisodeVideoTest, CaptionChangesFramesOnlyInsideItsBox) {
  VideoSettings settings;  // wide enough for the whole caption at scale 1
  settings.width = 320;
  settings.height = 240;
  const auto plain = frames(settings);
  settings.caption = true;
  const auto captioned = frames(settings);
  ASSERT_EQ(plain.size(), std::size_t(kFramesPerEpisode));
  ASSERT_EQ(captioned.size(), plain.size());

  const render::CaptionStyle style = render::CaptionStyle::for_image_size(320, 240);
  std::string caption;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    const VideoFrame& frame = captioned[i].first;
    EXPECT_EQ(frame.step, int(i));
    EXPECT_EQ(frame.success, plain[i].first.success);
    format_video_caption("FetchReach", frame.episode, frame.step, frame.success, caption);
    const render::PixelRect box = render::caption_box(caption, style, 320, 240);
    ASSERT_LT(box.x + box.width, 320) << "the caption must fit, or the test proves little";
    int changed = 0;
    for (int y = 0; y < 240; ++y)
      for (int x = 0; x < 320; ++x) {
        const bool same =
            std::memcmp(plain[i].second.pixel(x, y), captioned[i].second.pixel(x, y), 3) == 0;
        if (!same) ++changed;
        if (!box.contains(x, y)) {
          ASSERT_TRUE(same) << "frame " << i << " pixel " << x << "," << y;
        }
      }
    EXPECT_GT(changed, box.width * box.height / 2) << "frame " << i;
  }
  // The scripted Reach succeeds: the caption's success goes from 0 to 1.
  EXPECT_FALSE(captioned.front().first.success);
  EXPECT_TRUE(captioned.back().first.success);
}

TEST_F(EpisodeVideoTest, SeveralCamerasSeeOneSimulation) {
  VideoSettings settings = small_settings();
  settings.cameras = {"default", "top"};
  const auto both = frames(settings);
  EXPECT_EQ(policy_calls_, kFramesPerEpisode - 1);  // one policy call (and env step) per step
  ASSERT_EQ(both.size(), std::size_t(2 * kFramesPerEpisode));
  settings.cameras = {"default"};
  const auto first = frames(settings);
  settings.cameras = {"top"};
  const auto second = frames(settings);
  for (int i = 0; i < kFramesPerEpisode; ++i) {
    const auto& [frame_default, image_default] = both[std::size_t(2 * i)];
    const auto& [frame_top, image_top] = both[std::size_t(2 * i + 1)];
    EXPECT_EQ(frame_default.camera_index, 0u);
    EXPECT_EQ(frame_top.camera_index, 1u);
    EXPECT_EQ(frame_default.step, i);
    EXPECT_EQ(frame_top.step, i);
    EXPECT_EQ(frame_top.success, frame_default.success);
    EXPECT_EQ(image_default.rgb, first[std::size_t(i)].second.rgb) << i;
    EXPECT_EQ(image_top.rgb, second[std::size_t(i)].second.rgb) << i;
    EXPECT_NE(image_default.rgb, image_top.rgb) << i;
  }
}

TEST_F(EpisodeVideoTest, OneVideoPerCameraNamedAfterIt) {
  VideoSettings settings = small_settings();
  settings.cameras = {"default", "side", "top"};
  settings.caption = true;
  const fs::path path = folder_ / "episode.mp4";
  const double success = record_episode_video(*env_, policy(), 1, kSeed, std::nullopt, settings,
                                              path.string(), on_reset());
  EXPECT_EQ(success, 1.0);
  EXPECT_EQ(files(), (std::vector<std::string>{"episode-side.mp4", "episode-top.mp4",
                                               "episode.mp4"}));  // no temporary file left
  for (const std::string& name : files()) {
    const render::VideoInfo info = render::probe_video((folder_ / name).string());
    EXPECT_EQ(info.frame_count, kFramesPerEpisode) << name;
    EXPECT_EQ(info.width, 64) << name;
    EXPECT_EQ(info.height, 48) << name;
  }
}

TEST_F(EpisodeVideoTest, BadCameraListsAndFailuresLeaveNoFile) {
  const std::string path = (folder_ / "episode.mp4").string();
  for (const std::vector<std::string>& cameras :
       {std::vector<std::string>{}, std::vector<std::string>{"default", "moon"},
        std::vector<std::string>{"top", "default", "top"}}) {
    VideoSettings settings = small_settings();
    settings.cameras = cameras;
    EXPECT_THROW(record_episode_video(*env_, policy(), 1, kSeed, std::nullopt, settings, path),
                 std::invalid_argument);
    EXPECT_TRUE(files().empty());
  }
  // A failure in the middle of the episode: neither camera's video appears, nor a temporary.
  VideoSettings settings = small_settings();
  settings.cameras = {"default", "top"};
  const VideoPolicy failing = [this](const rl::GoalObservation&, Eigen::Ref<Eigen::VectorXd>) {
    if (++policy_calls_ == 20) throw std::runtime_error("policy failed");
  };
  EXPECT_THROW(record_episode_video(*env_, failing, 1, kSeed, std::nullopt, settings, path),
               std::runtime_error);
  EXPECT_TRUE(files().empty());
}

TEST_F(EpisodeVideoTest, AFailureLeavesEarlierVideosAsTheyWere) {
  const fs::path first = folder_ / "episode.mp4";
  const fs::path second = folder_ / "episode-top.mp4";
  for (const fs::path& old : {first, second})
    std::ofstream(old) << "old " << old.filename().string();
  VideoSettings settings = small_settings();
  settings.cameras = {"default", "top"};
  const VideoPolicy failing = [this](const rl::GoalObservation&, Eigen::Ref<Eigen::VectorXd>) {
    if (++policy_calls_ == 20) throw std::runtime_error("policy failed");
  };
  EXPECT_THROW(
      record_episode_video(*env_, failing, 1, kSeed, std::nullopt, settings, first.string()),
      std::runtime_error);
  EXPECT_EQ(files(), (std::vector<std::string>{"episode-top.mp4", "episode.mp4"}));
  for (const fs::path& old : {first, second}) {
    std::ifstream file(old);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(file), {}),
              "old " + old.filename().string());
  }
}

}  // namespace
}  // namespace nsr::experiments
