#pragma once
// Post-process anti-aliasing of a rendered frame on the CPU, in the manner of FXAA: it smooths
// the staircase along geometric edges from the image alone (no extra samples).
//
// llvmpipe makes the GPU-side options slow: 4x MSAA rasterises, stores and resolves four samples
// a pixel (+8 ms a 640x480 frame), and even a full-screen shader pass that only copies the image
// costs 3 ms. This pass reads the frame once as it is converted from GL's RGBA rows to the
// Image (about 1 ms for 640x480).

#include <cstdint>
#include <vector>

#include "render/image.h"

namespace nsr::render {

// Converts a frame read back from GL (RGBA8, rows bottom to top) into `out` (RGB8, rows top to
// bottom, resized as needed) with edges anti-aliased.
//
// Per pixel, with L the luma of the sRGB values (0.299 R + 0.587 G + 0.114 B):
// - a pixel whose 4 neighbours' luma stays within max(0.0312, 0.125 * max) of its own is copied;
// - otherwise the edge's orientation comes from the second differences of the 3x3 block, its
//   side from the larger step to a neighbour across it; the pass walks along the edge, half a
//   pixel across it, up to 8 pixels each way to where the edge's luma changes by a quarter of
//   that step, and blends the pixel towards its neighbour across the edge by
//   0.5 - (distance to the nearer end) / (edge length) when that end turns the pixel's way, or
//   at least by 0.75 s^2, s = smoothstep of the pixel's contrast to its neighbourhood average.
// The result is deterministic (the same frame gives the same bytes).
class Antialiasing {
 public:
  // Anti-aliases `rgba` (width x height, bottom row first) into `out`.
  void apply(const std::uint8_t* rgba, int width, int height, Image& out);

 private:
  std::vector<float> luma_;  // per pixel, top row first (reused between frames)
};

}  // namespace nsr::render
