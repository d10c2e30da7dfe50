#include "render/antialiasing.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace nsr::render {
namespace {

// Contrast below which a pixel is left alone: absolute, and relative to the brightest luma.
constexpr float kMinContrast = 0.0312f;
constexpr float kRelativeContrast = 0.125f;
constexpr int kMaxEdgeSteps = 8;  // pixels walked along an edge each way

float luma_of(const std::uint8_t* rgb) {
  return (0.299f * rgb[0] + 0.587f * rgb[1] + 0.114f * rgb[2]) * (1.0f / 255.0f);
}

float smoothstep01(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x * x * (3.0f - 2.0f * x);
}

}  // namespace

void Antialiasing::apply(const std::uint8_t* rgba, int width, int height, Image& out) {
  if (out.width != width || out.height != height) out = Image(width, height);
  const std::size_t w = static_cast<std::size_t>(width);

  // ------------------------------------------------------------------ flip, drop alpha, luma
  luma_.resize(w * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* source = rgba + static_cast<std::size_t>(height - 1 - y) * w * 4;
    std::uint8_t* target = out.pixel(0, y);
    float* luma_row = luma_.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < width; ++x) {
      target[3 * x] = source[4 * x];
      target[3 * x + 1] = source[4 * x + 1];
      target[3 * x + 2] = source[4 * x + 2];
      luma_row[x] = luma_of(target + 3 * x);
    }
  }
  if (width < 3 || height < 3) return;

  // ------------------------------------------------------------------ edges
  // Blends read the unblended input (`rgba`), so each pixel's result depends on the input only.
  auto input_pixel = [&](int x, int y) {
    return rgba + (static_cast<std::size_t>(height - 1 - y) * w + static_cast<std::size_t>(x)) * 4;
  };
  auto L = [&](int x, int y) {
    x = std::clamp(x, 0, width - 1);
    y = std::clamp(y, 0, height - 1);
    return luma_[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)];
  };
  for (int y = 1; y < height - 1; ++y) {
    const float* up_row = luma_.data() + static_cast<std::size_t>(y - 1) * w;
    const float* row = luma_.data() + static_cast<std::size_t>(y) * w;
    const float* down_row = luma_.data() + static_cast<std::size_t>(y + 1) * w;
    for (int x = 1; x < width - 1; ++x) {
      const float m = row[x];
      const float n = up_row[x], s = down_row[x], e = row[x + 1], west = row[x - 1];
      const float lo = std::min({m, n, s, e, west});
      const float hi = std::max({m, n, s, e, west});
      const float range = hi - lo;
      if (range < std::max(kMinContrast, kRelativeContrast * hi)) continue;  // no edge here
      const float ne = up_row[x + 1], nw = up_row[x - 1];
      const float se = down_row[x + 1], sw = down_row[x - 1];

      // Orientation: a horizontal edge has large second differences across rows.
      const float across_rows = 2.0f * std::abs(n + s - 2.0f * m) + std::abs(ne + se - 2.0f * e) +
                                std::abs(nw + sw - 2.0f * west);
      const float across_columns = 2.0f * std::abs(e + west - 2.0f * m) +
                                   std::abs(ne + nw - 2.0f * n) + std::abs(se + sw - 2.0f * s);
      const bool horizontal = across_rows >= across_columns;
      // The side: towards the neighbour with the larger step in luma.
      const float first = horizontal ? n : west;
      const float second = horizontal ? s : e;
      const bool towards_first = std::abs(first - m) >= std::abs(second - m);
      const float other = towards_first ? first : second;
      const int across_x = horizontal ? 0 : (towards_first ? -1 : 1);
      const int across_y = horizontal ? (towards_first ? -1 : 1) : 0;
      const int along_x = horizontal ? 1 : 0;
      const int along_y = horizontal ? 0 : 1;
      const float gradient = 0.25f * std::abs(other - m);
      const float edge_luma = 0.5f * (other + m);

      // Walk along the edge, half a pixel across it, to its ends.
      auto edge_at = [&](int k) {
        const int px = x + k * along_x, py = y + k * along_y;
        return 0.5f * (L(px, py) + L(px + across_x, py + across_y)) - edge_luma;
      };
      float back_distance = kMaxEdgeSteps, forward_distance = kMaxEdgeSteps;
      float back_end = 0.0f, forward_end = 0.0f;
      for (int k = 1; k <= kMaxEdgeSteps; ++k) {
        back_end = edge_at(-k);
        if (std::abs(back_end) >= gradient) {
          back_distance = static_cast<float>(k);
          break;
        }
      }
      for (int k = 1; k <= kMaxEdgeSteps; ++k) {
        forward_end = edge_at(k);
        if (std::abs(forward_end) >= gradient) {
          forward_distance = static_cast<float>(k);
          break;
        }
      }
      const bool back_nearer = back_distance < forward_distance;
      const float nearest = std::min(back_distance, forward_distance);
      const float end_luma = back_nearer ? back_end : forward_end;
      // Blend only where the nearer end turns the same way as this pixel's side of the edge.
      const float edge_blend = ((m - edge_luma < 0.0f) != (end_luma < 0.0f))
                                   ? 0.5f - nearest / (back_distance + forward_distance)
                                   : 0.0f;
      // Sub-pixel contrast: how far the pixel stands out from its neighbourhood's average.
      const float average = (2.0f * (n + s + e + west) + ne + nw + se + sw) / 12.0f;
      const float contrast = smoothstep01(std::abs(average - m) / range);
      const float blend = std::max(edge_blend, 0.75f * contrast * contrast);

      const std::uint8_t* a = input_pixel(x, y);
      const std::uint8_t* b = input_pixel(x + across_x, y + across_y);
      std::uint8_t* target = out.pixel(x, y);
      for (int c = 0; c < 3; ++c)
        target[c] = static_cast<std::uint8_t>(std::lround(a[c] + blend * (b[c] - a[c])));
    }
  }
}

}  // namespace nsr::render
