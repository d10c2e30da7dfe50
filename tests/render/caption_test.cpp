// Tests of render/caption: white glyph pixels exactly where the font has them, on a box that
// darkens what lies under it and leaves everything outside untouched; integer scales; the same
// text draws the same pixels; characters without a glyph draw the missing-glyph box; clipping
// at the image's edges; the style for a frame size and bad styles.

#include "render/caption.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "render/bitmap_font.h"
#include "render/image.h"

namespace nsr::render {
namespace {

constexpr int kWidth = 64;   // small images keep the tests fast
constexpr int kHeight = 48;  // small images keep the tests fast

// An image whose pixels all differ from their neighbours (a colour ramp), so any change shows.
Image ramp_image(int width = kWidth, int height = kHeight) {
  Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      std::uint8_t* pixel = image.pixel(x, y);
      pixel[0] = static_cast<std::uint8_t>(40 + 3 * x);
      pixel[1] = static_cast<std::uint8_t>(60 + 4 * y);
      pixel[2] = static_cast<std::uint8_t>(200 - x - y);
    }
  return image;
}

// Whether pixel (x, y) is white.
bool is_white(const Image& image, int x, int y) {
  const std::uint8_t* pixel = image.pixel(x, y);
  return pixel[0] == 255 && pixel[1] == 255 && pixel[2] == 255;
}

// Whether pixel (x, y) of `image` is that of `original` darkened by `opacity`.
bool is_darkened(const Image& image, const Image& original, int x, int y, int opacity) {
  for (int channel = 0; channel < 3; ++channel) {
    const int before = original.pixel(x, y)[channel];
    if (image.pixel(x, y)[channel] != (before * (255 - opacity) + 127) / 255) return false;
  }
  return true;
}

// Whether `text`'s glyphs have font pixel (fx, fy), counted from the text's top-left corner.
bool font_pixel_set(const std::string& text, int fx, int fy) {
  const int index = fx / BitmapFont::kAdvance;
  const int column = fx % BitmapFont::kAdvance;
  if (fy < 0 || fy >= BitmapFont::kGlyphHeight || index >= int(text.size()) ||
      column >= BitmapFont::kGlyphWidth)
    return false;
  return BitmapFont::is_set(BitmapFont::glyph(text[std::size_t(index)]), column, fy);
}

// Checks every pixel of `image` against `original` with `text` drawn in `style`: white where the
// font has a pixel, darkened elsewhere in the box, unchanged outside.
void expect_caption(const Image& image, const Image& original, const std::string& text,
                    const CaptionStyle& style) {
  const PixelRect box = caption_box(text, style, image.width, image.height);
  const int text_left = (style.margin + style.padding) * style.scale;
  int white = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      if (!box.contains(x, y)) {
        ASSERT_EQ(0, std::memcmp(image.pixel(x, y), original.pixel(x, y), 3)) << x << "," << y;
        continue;
      }
      const int fx = x - text_left;
      const int fy = y - text_left;
      const bool set =
          fx >= 0 && fy >= 0 && font_pixel_set(text, fx / style.scale, fy / style.scale);
      if (set) {
        ASSERT_TRUE(is_white(image, x, y)) << x << "," << y;
        ++white;
      } else {
        ASSERT_TRUE(is_darkened(image, original, x, y, style.box_opacity)) << x << "," << y;
      }
    }
  EXPECT_GT(white, 0) << "no text pixel drawn";
}

TEST(Caption, TextIsWhiteOnTheDarkenedBoxAndNothingElseChanges) {
  const Image original = ramp_image();
  Image image = original;
  const CaptionStyle style;  // scale 1
  const std::string text = "t 17: 5%";
  const PixelRect box = draw_caption(image, text, style);
  EXPECT_EQ(box.x, style.margin);
  EXPECT_EQ(box.y, style.margin);
  EXPECT_EQ(box.width, BitmapFont::text_width(text) + 2 * style.padding);
  EXPECT_EQ(box.height, BitmapFont::kGlyphHeight + 2 * style.padding);
  expect_caption(image, original, text, style);
  // The stem of the first glyph, 't', at column 1 of its top row.
  EXPECT_TRUE(is_white(image, style.margin + style.padding + 1, style.margin + style.padding));
}

TEST(Caption, EachFontPixelIsAScaleByScaleBlock) {
  const Image original = ramp_image(160, 120);
  Image image = original;
  CaptionStyle style;
  style.scale = 3;
  style.box_opacity = 255;  // black box
  const PixelRect box = draw_caption(image, "Ag", style);
  EXPECT_EQ(box.width, (BitmapFont::text_width("Ag") + 2 * style.padding) * 3);
  EXPECT_EQ(box.height, (BitmapFont::kGlyphHeight + 2 * style.padding) * 3);
  expect_caption(image, original, "Ag", style);
  const std::uint8_t* corner = image.pixel(box.x, box.y);
  EXPECT_EQ(corner[0] + corner[1] + corner[2], 0);  // opacity 255: black
}

TEST(Caption, TheSameTextDrawsTheSamePixels) {
  const std::string text = "FetchPush  episode 3  t 17  success 0";
  Image first = ramp_image(320, 48);
  Image second = ramp_image(320, 48);
  draw_caption(first, text, CaptionStyle{});
  draw_caption(second, text, CaptionStyle{});
  EXPECT_EQ(first.rgb, second.rgb);
  Image other = ramp_image(320, 48);
  draw_caption(other, "FetchPush  episode 3  t 18  success 0", CaptionStyle{});
  EXPECT_NE(first.rgb, other.rgb);
}

TEST(Caption, CharactersWithoutAGlyphDrawTheMissingGlyphBox) {
  // Each byte without a glyph (a control character, DEL, the two bytes of UTF-8 'e acute')
  // takes one advance and draws BitmapFont::missing_glyph(); all such bytes look the same.
  const Image original = ramp_image();
  Image control = original;
  Image utf8 = original;
  draw_caption(control, "a\x01\x7f", CaptionStyle{});
  draw_caption(utf8, "a\xc3\xa9", CaptionStyle{});
  EXPECT_EQ(control.rgb, utf8.rgb);
  expect_caption(control, original, "a\x01\x7f", CaptionStyle{});
  const int text_corner = CaptionStyle{}.margin + CaptionStyle{}.padding;  // x and y
  const int second_glyph = text_corner + BitmapFont::kAdvance;
  for (int y = 0; y < 7; ++y)  // the box's left edge, in the second character's cell
    EXPECT_TRUE(is_white(control, second_glyph, text_corner + y)) << y;
}

TEST(Caption, ClipsAtTheImageEdges) {
  // Wider than the image: the box and the text stop at the right edge.
  const Image original = ramp_image(32, 12);
  Image image = original;
  const std::string text = "FetchPickAndPlace  episode 0";
  const PixelRect box = draw_caption(image, text, CaptionStyle{});
  EXPECT_EQ(box.x + box.width, 32);
  EXPECT_EQ(box.y + box.height, 12);
  expect_caption(image, original, text, CaptionStyle{});
  // A margin beyond the image: nothing drawn.
  CaptionStyle far;
  far.margin = 100;
  Image untouched = original;
  EXPECT_TRUE(draw_caption(untouched, text, far).empty());
  EXPECT_EQ(untouched.rgb, original.rgb);
  // Empty text: no box.
  EXPECT_TRUE(draw_caption(untouched, "", CaptionStyle{}).empty());
  EXPECT_EQ(untouched.rgb, original.rgb);
}

TEST(Caption, AHugePaddingDarkensTheImageAndDrawsNoText) {
  // margin + padding beyond int: the text starts far outside the image (no overflow to the left).
  const Image original = ramp_image();
  Image image = original;
  CaptionStyle style;
  style.padding = 2147483647 - 1;
  const PixelRect box = draw_caption(image, "Ag", style);
  EXPECT_EQ(box.x, style.margin);
  EXPECT_EQ(box.x + box.width, kWidth);
  EXPECT_EQ(box.y + box.height, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      if (box.contains(x, y)) {
        ASSERT_TRUE(is_darkened(image, original, x, y, style.box_opacity)) << x << "," << y;
      }
}

TEST(Caption, StyleForAFrameSize) {
  EXPECT_EQ(CaptionStyle::for_image_size(64, 48).scale, 1);
  EXPECT_EQ(CaptionStyle::for_image_size(320, 240).scale, 1);
  EXPECT_EQ(CaptionStyle::for_image_size(640, 480).scale, 2);
  EXPECT_EQ(CaptionStyle::for_image_size(1920, 480).scale, 2);
  EXPECT_EQ(CaptionStyle::for_image_size(480, 960).scale, 1);
  // The longest caption of the tasks (below 100 episodes) fits 640x480 at its scale.
  const std::string longest = "FetchPickAndPlaceDense  episode 99  t 50  success 1";
  const CaptionStyle style = CaptionStyle::for_image_size(640, 480);
  EXPECT_LT(caption_box(longest, style, 100000, 480).width + style.margin * style.scale, 640);
}

TEST(Caption, BadStylesAndImagesAreErrors) {
  Image image = ramp_image();
  CaptionStyle style;
  style.scale = 0;
  EXPECT_THROW(draw_caption(image, "x", style), std::invalid_argument);
  style = CaptionStyle{};
  style.box_opacity = 256;
  EXPECT_THROW(draw_caption(image, "x", style), std::invalid_argument);
  style = CaptionStyle{};
  style.padding = -1;
  EXPECT_THROW(caption_box("x", style, kWidth, kHeight), std::invalid_argument);
  image.rgb.pop_back();
  EXPECT_THROW(draw_caption(image, "x", CaptionStyle{}), std::invalid_argument);
}

}  // namespace
}  // namespace nsr::render
