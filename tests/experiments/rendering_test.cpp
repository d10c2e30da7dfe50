// Tests of experiments/rendering: the one line of what needs rendering in a build without it,
// and the refusal of a config that asks for videos there (accepted where rendering is built).

#include "experiments/rendering.h"

#include <gtest/gtest.h>

#include <string>

#include "experiments/experiment_config.h"

namespace nsr::experiments {
namespace {

// The text every refusal ends with.
constexpr const char* kReason =
    "this build has no rendering (configured with -DNSR_WITH_RENDER=OFF); reconfigure with "
    "-DNSR_WITH_RENDER=ON to make images and videos";

TEST(RenderingTest, TheReasonIsOneLineNamingTheOption) {
  EXPECT_STREQ(kNoRenderingReason, kReason);
  EXPECT_STREQ(NoRenderingError().what(), kReason);
  EXPECT_EQ(NoRenderingError("FetchPush: render()").what(),
            std::string("FetchPush: render(): ") + kReason);
}

TEST(RenderingTest, AConfigWithoutVideosIsAcceptedInEveryBuild) {
  ExperimentConfig config;
  config.source_file = "runs.yaml";
  config.video_every_epochs = 0;
  config.video_camera = "top,default";  // the other video keys do not ask for videos
  config.video_caption = true;
  EXPECT_NO_THROW(check_config_renderable(config));
}

// Evaluation videos: made where rendering is built, refused before training where it is not.
TEST(RenderingTest, AConfigWithVideosIsRefusedOnlyWithoutRendering) {
  ExperimentConfig config;
  config.source_file = "runs.yaml";
  config.video_every_epochs = 5;
  if (kRenderingBuilt) {
    EXPECT_NO_THROW(check_config_renderable(config));
    return;
  }
  try {
    check_config_renderable(config);
    FAIL() << "a config asking for videos was accepted without rendering";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()),
              "runs.yaml: key 'video_every_epochs': 5 asks for evaluation videos, but this build "
              "has no rendering (configured with -DNSR_WITH_RENDER=OFF); set video_every_epochs: "
              "0 to train without videos, or reconfigure with -DNSR_WITH_RENDER=ON");
  }
}

}  // namespace
}  // namespace nsr::experiments
