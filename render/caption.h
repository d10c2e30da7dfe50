#pragma once
// Captions drawn on the CPU into read-back images (render/image.h): one line of white text in
// the project's bitmap font (render/bitmap_font.h) on a dark translucent box at the top-left
// corner, readable on any background. Used for the episode videos' task/episode/step/success
// line.

#include <string_view>

#include "render/image.h"

namespace nsr::render {

// A rectangle of pixels: columns [x, x + width), rows [y, y + height) (y down from the top row).
struct PixelRect {
  int x = 0;       // left column
  int y = 0;       // top row
  int width = 0;   // columns (0: empty)
  int height = 0;  // rows (0: empty)

  // Whether the rectangle covers no pixel.
  bool empty() const { return width <= 0 || height <= 0; }
  // Whether pixel (px, py) lies inside.
  bool contains(int px, int py) const {
    return px >= x && px < x + width && py >= y && py < y + height;
  }
};

// How a caption looks. Lengths are in font pixels, each drawn as scale x scale image pixels.
struct CaptionStyle {
  int scale = 1;          // image pixels per font pixel, >= 1
  int margin = 2;         // from the image's top and left edges to the box, >= 0
  int padding = 2;        // from the box's edges to the text, >= 0
  int box_opacity = 160;  // how much the box darkens what lies under it: 0 (not) to 255 (black)

  // The style for a width x height frame: scale min(width / 320, height / 240), at least 1
  // (1 at 320x240 and below, 2 at 640x480), so a caption of ~50 characters fits the width.
  static CaptionStyle for_image_size(int width, int height);
};

// The box a caption of `text` covers in a width x height image: at (margin, margin) x scale,
// (BitmapFont::text_width(text) + 2 padding) x (BitmapFont::kGlyphHeight + 2 padding) font
// pixels, clipped to the image; empty for empty text. Throws std::invalid_argument on a style
// out of range (naming the field).
PixelRect caption_box(std::string_view text, const CaptionStyle& style, int width, int height);

// Draws `text` on `image`: the pixels of caption_box() darkened by box_opacity, then every set
// glyph pixel white (255, 255, 255), all clipped to the image; nothing outside the box changes.
// One advance per byte: a character without a glyph draws BitmapFont::missing_glyph(). Returns
// the box. Allocates nothing. Throws std::invalid_argument on a bad style or an image whose
// buffer does not match its size.
PixelRect draw_caption(Image& image, std::string_view text, const CaptionStyle& style);

}  // namespace nsr::render
