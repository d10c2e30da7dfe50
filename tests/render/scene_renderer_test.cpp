// The off-screen renderer on the first frame of a FetchPickAndPlace episode: objects appear
// where the camera projects them, in their colours; frames are reproducible; any size works;
// PNGs read back.

#include "render/scene_renderer.h"

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "render/camera.h"
#include "render/image.h"
#include "render/png_writer.h"
#include "sim/fetch_env.h"

namespace nsr::render {
namespace {

constexpr int kWidth = 320;
constexpr int kHeight = 240;
constexpr std::uint64_t kSeed = 1;

// RGB of one pixel.
struct Rgb {
  int r, g, b;
  int max() const { return std::max({r, g, b}); }
  int min() const { return std::min({r, g, b}); }
};

// The pixel where `p_W` projects (it must be in view).
Rgb pixel_at(const Image& image, const Camera& camera, const Eigen::Vector3d& p_W) {
  const auto pixel = camera.project(p_W, image.width, image.height);
  EXPECT_TRUE(pixel.has_value()) << "point " << p_W.transpose() << " is out of view";
  if (!pixel) return {0, 0, 0};
  const std::uint8_t* p = image.pixel(static_cast<int>(pixel->x()), static_cast<int>(pixel->y()));
  return {p[0], p[1], p[2]};
}

// The env and the snapshot of its first frame.
class SceneRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    env_ = sim::make_fetch_env("FetchPickAndPlace");
    env_->reset(kSeed);
    snapshot_ = env_->scene_snapshot();
  }

  // The centre of the visual named `name`.
  Eigen::Vector3d centre_of(const std::string& name) const {
    for (const sim::SceneVisual& visual : snapshot_.visuals)
      if (visual.name == name) return visual.X_WV.translation();
    ADD_FAILURE() << "no visual named " << name;
    return Eigen::Vector3d::Zero();
  }

  std::unique_ptr<sim::FetchEnv> env_;
  sim::SceneSnapshot snapshot_;
};

TEST_F(SceneRendererTest, ObjectsHaveTheirColoursWhereTheyProject) {
  const Camera camera = Camera::named("default");
  SceneRenderer renderer;
  const Image image = renderer.render(snapshot_, camera, kWidth, kHeight);
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);

  // The goal: a red sphere.
  const Rgb goal = pixel_at(image, camera, env_->goal());
  EXPECT_GT(goal.r, 120);
  EXPECT_GT(goal.r, goal.g + 60);
  EXPECT_GT(goal.r, goal.b + 60);

  // The cube: dark grey (rgba 0.2), on the table.
  const Rgb cube = pixel_at(image, camera, env_->X_WObject().translation());
  EXPECT_LT(cube.max(), 130);
  EXPECT_LT(cube.max() - cube.min(), 25);

  // The table top (near white, 0.93), halfway between the cube and the table's far corner.
  const Eigen::Vector3d table = centre_of("table");
  const Eigen::Vector3d table_top(table.x() + 0.15, table.y() + 0.2, 0.4 + 1e-3);
  const Rgb top = pixel_at(image, camera, table_top);
  EXPECT_GT(top.min(), 150);
  EXPECT_LT(top.max() - top.min(), 25);

  // The gripper: its links (white palm, grey fingers: neutral colours) are where the grip
  // projects, and drawing the scene without them changes that pixel.
  const Eigen::Vector3d p_WGrip = env_->robot().p_WGrip();
  const Rgb gripper = pixel_at(image, camera, centre_of("gripper_link"));
  const Rgb grip = pixel_at(image, camera, p_WGrip);
  EXPECT_LT(gripper.max() - gripper.min(), 20);
  sim::SceneSnapshot without_gripper = snapshot_;
  std::erase_if(without_gripper.visuals, [](const sim::SceneVisual& visual) {
    return visual.name.find("gripper") != std::string::npos;
  });
  const Image bare = renderer.render(without_gripper, camera, kWidth, kHeight);
  const Rgb bare_gripper = pixel_at(bare, camera, centre_of("gripper_link"));
  const Rgb bare_grip = pixel_at(bare, camera, p_WGrip);
  const auto differ = [](const Rgb& a, const Rgb& b) {
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b) > 30;
  };
  EXPECT_TRUE(differ(gripper, bare_gripper) || differ(grip, bare_grip));

  // The table and the cube look different (the cube is drawn, not just the table).
  EXPECT_GT(top.min(), cube.max() + 50);
}

TEST_F(SceneRendererTest, SameEpisodeRendersBitIdenticalFrames) {
  const Camera camera = Camera::named("default");
  SceneRenderer renderer;
  const Image first = renderer.render(snapshot_, camera, kWidth, kHeight);
  const Image second = renderer.render(snapshot_, camera, kWidth, kHeight);
  EXPECT_EQ(first.rgb, second.rgb);

  // A fresh renderer and a fresh env of the same episode give the same frame too.
  const std::unique_ptr<sim::FetchEnv> env = sim::make_fetch_env("FetchPickAndPlace");
  env->reset(kSeed);
  const Image third = render_snapshot(env->scene_snapshot(), camera, kWidth, kHeight);
  EXPECT_EQ(first.rgb, third.rgb);
}

TEST_F(SceneRendererTest, AnySizeWorks) {
  SceneRenderer renderer;
  for (const auto& [width, height] :
       std::vector<std::pair<int, int>>{{1, 1}, {37, 23}, {23, 37}, {640, 480}, {200, 10}}) {
    const Image image = renderer.render(snapshot_, Camera::named("default"), width, height);
    EXPECT_EQ(image.width, width);
    EXPECT_EQ(image.height, height);
    ASSERT_EQ(image.rgb.size(), static_cast<std::size_t>(width) * height * 3);
  }
  EXPECT_THROW(renderer.render(snapshot_, Camera::named("default"), 0, 10), std::invalid_argument);
  EXPECT_THROW(renderer.render(snapshot_, Camera::named("default"), 10, renderer.max_size() + 1),
               std::invalid_argument);
}

TEST_F(SceneRendererTest, EveryNamedCameraSeesTheTable) {
  SceneRenderer renderer;
  for (const std::string& name : Camera::names()) {
    const Camera camera = Camera::named(name);
    const Image image = renderer.render(snapshot_, camera, kWidth, kHeight);
    const Rgb top = pixel_at(image, camera, Eigen::Vector3d(1.3, 0.75, 0.401));
    EXPECT_GT(top.min(), 120) << name;
  }
  EXPECT_THROW(Camera::named("nope"), std::invalid_argument);
}

TEST_F(SceneRendererTest, PngReadsBack) {
  SceneRenderer renderer;
  const Image image = renderer.render(snapshot_, Camera::named("default"), kWidth, kHeight);
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "scene_renderer_test_pick_and_place.png")
          .string();
  write_png(image, path);
  std::printf("rendered %s\n", path.c_str());

  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
  png.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(png));
  ASSERT_TRUE(png_image_finish_read(&png, nullptr, pixels.data(), 0, nullptr)) << png.message;
  EXPECT_EQ(static_cast<int>(png.width), kWidth);
  EXPECT_EQ(static_cast<int>(png.height), kHeight);
  EXPECT_EQ(pixels, image.rgb);

  EXPECT_THROW(write_png(image, "/nonexistent-folder/x.png"), std::runtime_error);
}

}  // namespace
}  // namespace nsr::render
