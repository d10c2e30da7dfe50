// The CPU post-process anti-aliasing (render/antialiasing): conversion from GL's RGBA rows, edges
// smoothed, flat areas and the far side of edges left alone.

#include "render/antialiasing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace nsr::render {
namespace {

// A width x height RGBA frame as GL reads it back (bottom row first), from a function of the
// pixel (x, y-from-top) giving a grey level.
template <typename Grey>
std::vector<std::uint8_t> frame(int width, int height, Grey grey) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = rgba.data() + (static_cast<std::size_t>(height - 1 - y) * width + x) * 4;
      p[0] = p[1] = p[2] = grey(x, y);
      p[3] = 255;
    }
  return rgba;
}

TEST(Antialiasing, FlipsRowsDropsAlphaAndLeavesFlatImagesAlone) {
  // A gentle horizontal gradient, the top row 3 levels brighter: no contrast reaches the
  // threshold, so the output is the input, top row first.
  const int width = 16, height = 8;
  auto grey = [](int x, int y) { return static_cast<std::uint8_t>(100 + x + (y == 0 ? 3 : 0)); };
  const std::vector<std::uint8_t> rgba = frame(width, height, grey);
  Image out;
  Antialiasing antialiasing;
  antialiasing.apply(rgba.data(), width, height, out);
  ASSERT_EQ(out.width, width);
  ASSERT_EQ(out.height, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(out.pixel(x, y)[c], grey(x, y)) << x << "," << y;
}

TEST(Antialiasing, SmoothsAStaircaseEdgeOnlyAlongIt) {
  // A shallow black-white edge: white above the line y = 20 + x / 8 (a staircase of 8-pixel
  // steps), black below.
  const int width = 64, height = 48;
  auto grey = [](int x, int y) { return static_cast<std::uint8_t>(y < 20 + x / 8 ? 255 : 0); };
  const std::vector<std::uint8_t> rgba = frame(width, height, grey);
  Image out;
  Antialiasing antialiasing;
  antialiasing.apply(rgba.data(), width, height, out);
  int blended = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int value = out.pixel(x, y)[0];
      const int edge_row = 20 + x / 8;
      if (y < edge_row - 1 || y > edge_row) {
        EXPECT_EQ(value, grey(x, y)) << "away from the edge: " << x << "," << y;
      } else if (value != grey(x, y)) {
        ++blended;
        EXPECT_GT(value, 0);
        EXPECT_LT(value, 255);
      }
    }
  // Along the 8-pixel steps, a ramp of intermediate greys on both rows of the edge.
  EXPECT_GT(blended, 40);
}

TEST(Antialiasing, SameFrameGivesTheSameBytesAndReusesTheImage) {
  const int width = 40, height = 30;
  auto grey = [](int x, int y) {
    return static_cast<std::uint8_t>((x * 7 + y * 13) % 5 ? 30 : 220);
  };
  const std::vector<std::uint8_t> rgba = frame(width, height, grey);
  Image a, b;
  Antialiasing antialiasing;
  antialiasing.apply(rgba.data(), width, height, a);
  antialiasing.apply(rgba.data(), width, height, b);
  EXPECT_EQ(a.rgb, b.rgb);
  Antialiasing fresh;
  Image c(3, 3);
  fresh.apply(rgba.data(), width, height, c);  // resized to the frame
  EXPECT_EQ(c.rgb, a.rgb);
}

TEST(Antialiasing, TinyFramesAreConverted) {
  const std::vector<std::uint8_t> rgba = frame(2, 1, [](int x, int) { return x ? 200 : 10; });
  Image out;
  Antialiasing().apply(rgba.data(), 2, 1, out);
  EXPECT_EQ(out.pixel(0, 0)[0], 10);
  EXPECT_EQ(out.pixel(1, 0)[2], 200);
}

}  // namespace
}  // namespace nsr::render
