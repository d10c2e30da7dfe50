// Captions on read-back images (see caption.h).

#include "render/caption.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "render/bitmap_font.h"

namespace nsr::render {
namespace {

// ---------------------------------------------------------------------------------------------
// Checks
// ---------------------------------------------------------------------------------------------

// Throws std::invalid_argument naming the first field of `style` out of range.
void check_style(const CaptionStyle& style) {
  const auto fail = [](const std::string& field, const std::string& range, int value) {
    throw std::invalid_argument("caption: " + field + " must be " + range + ", got " +
                                std::to_string(value));
  };
  if (style.scale < 1) fail("scale", ">= 1", style.scale);
  if (style.margin < 0) fail("margin", ">= 0", style.margin);
  if (style.padding < 0) fail("padding", ">= 0", style.padding);
  if (style.box_opacity < 0 || style.box_opacity > 255)
    fail("box_opacity", "in [0, 255]", style.box_opacity);
}

// ---------------------------------------------------------------------------------------------
// Pixels
// ---------------------------------------------------------------------------------------------

// `value` darkened by `opacity` (0..255) towards black, rounded to nearest.
std::uint8_t darkened(std::uint8_t value, int opacity) {
  return static_cast<std::uint8_t>((int(value) * (255 - opacity) + 127) / 255);
}

// Darkens every pixel of `rect` (inside the image) by `opacity`.
void darken(Image& image, const PixelRect& rect, int opacity) {
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    std::uint8_t* byte = image.pixel(rect.x, y);
    std::uint8_t* const end = byte + std::size_t(rect.width) * 3;
    for (; byte != end; ++byte) *byte = darkened(*byte, opacity);
  }
}

// Sets the pixels of the rectangle [x0, x1) x [y0, y1) (inside the image) to white.
void fill_white(Image& image, int x0, int y0, int x1, int y1) {
  for (int y = y0; y < y1; ++y) std::fill_n(image.pixel(x0, y), std::size_t(x1 - x0) * 3, 255);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Style and layout
// ---------------------------------------------------------------------------------------------

CaptionStyle CaptionStyle::for_image_size(int width, int height) {
  CaptionStyle style;
  style.scale = std::max(1, std::min(width / 320, height / 240));
  return style;
}

PixelRect caption_box(std::string_view text, const CaptionStyle& style, int width, int height) {
  check_style(style);
  if (text.empty() || width <= 0 || height <= 0) return {};
  // In 64 bits: a long text at a large scale must not overflow before it is clipped.
  const long long left = 1LL * style.margin * style.scale;
  const long long top = left;
  const long long right = left + (BitmapFont::text_width(text) + 2LL * style.padding) * style.scale;
  const long long bottom =
      top + (1LL * BitmapFont::kGlyphHeight + 2LL * style.padding) * style.scale;
  PixelRect box;
  box.x = int(std::min<long long>(left, width));
  box.y = int(std::min<long long>(top, height));
  box.width = int(std::min<long long>(right, width)) - box.x;
  box.height = int(std::min<long long>(bottom, height)) - box.y;
  if (box.empty()) return {};
  return box;
}

// ---------------------------------------------------------------------------------------------
// Drawing
// ---------------------------------------------------------------------------------------------

PixelRect draw_caption(Image& image, std::string_view text, const CaptionStyle& style) {
  if (image.width < 0 || image.height < 0 ||
      image.rgb.size() != std::size_t(image.width) * std::size_t(image.height) * 3)
    throw std::invalid_argument("caption: the image's buffer does not match its size " +
                                std::to_string(image.width) + "x" + std::to_string(image.height));
  const PixelRect box = caption_box(text, style, image.width, image.height);
  if (box.empty()) return box;
  darken(image, box, style.box_opacity);

  const int scale = style.scale;
  const long long text_left = (1LL * style.margin + style.padding) * scale;  // no int overflow
  const long long text_top = text_left;
  const long long box_right = box.x + box.width;    // clipped: text beyond it is not drawn
  const long long box_bottom = box.y + box.height;  // clipped: rows below it are not drawn
  for (std::size_t i = 0; i < text.size(); ++i) {
    const long long glyph_left =
        text_left + static_cast<long long>(i) * BitmapFont::kAdvance * scale;
    if (glyph_left >= box_right) break;  // this and every later character lies outside
    const BitmapFont::Glyph& glyph = BitmapFont::glyph(text[i]);
    for (int gy = 0; gy < BitmapFont::kGlyphHeight; ++gy) {
      const long long y0 = text_top + 1LL * gy * scale;
      if (y0 >= box_bottom) break;
      const int y1 = int(std::min(y0 + scale, box_bottom));
      for (int gx = 0; gx < BitmapFont::kGlyphWidth; ++gx) {
        if (!BitmapFont::is_set(glyph, gx, gy)) continue;
        const long long x0 = glyph_left + 1LL * gx * scale;
        if (x0 >= box_right) break;
        fill_white(image, int(x0), int(y0), int(std::min(x0 + scale, box_right)), y1);
      }
    }
  }
  return box;
}

}  // namespace nsr::render
