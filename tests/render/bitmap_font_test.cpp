// Tests of render/bitmap_font: every printable ASCII character has a glyph of its own (all
// different, all inside their cell, only the space blank), characters without one share the
// hollow missing glyph, and text widths.

#include "render/bitmap_font.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace nsr::render {
namespace {

// Whether any pixel of `glyph` is set.
bool has_pixels(const BitmapFont::Glyph& glyph) {
  for (const std::uint8_t row : glyph)
    if (row != 0) return true;
  return false;
}

TEST(BitmapFont, EveryPrintableCharacterHasItsOwnGlyph) {
  std::set<BitmapFont::Glyph> seen;
  for (int code = 0x20; code <= 0x7e; ++code) {
    const char character = static_cast<char>(code);
    EXPECT_TRUE(BitmapFont::has_glyph(character)) << code;
    const BitmapFont::Glyph& glyph = BitmapFont::glyph(character);
    EXPECT_EQ(has_pixels(glyph), character != ' ') << "'" << character << "'";
    EXPECT_NE(glyph, BitmapFont::missing_glyph()) << "'" << character << "'";
    for (const std::uint8_t row : glyph)
      EXPECT_EQ(row >> BitmapFont::kGlyphWidth, 0) << "'" << character << "' leaves its cell";
    EXPECT_TRUE(seen.insert(glyph).second) << "'" << character << "' looks like another glyph";
  }
}

TEST(BitmapFont, CapitalsAndDigitsStandOnTheBaselineAndDescendersGoBelow) {
  constexpr int kBaselineRow = 6;  // the last row above the baseline
  for (const char character : std::string("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789acemnosuvwxz")) {
    const BitmapFont::Glyph& glyph = BitmapFont::glyph(character);
    EXPECT_NE(glyph[kBaselineRow], 0) << "'" << character << "' does not reach the baseline";
    for (int y = kBaselineRow + 1; y < BitmapFont::kGlyphHeight; ++y)
      EXPECT_EQ(glyph[std::size_t(y)], 0) << "'" << character << "' below the baseline";
  }
  for (const char character : std::string("gjpqy,;"))
    EXPECT_NE(BitmapFont::glyph(character)[7], 0) << "'" << character << "' has no descender";
}

TEST(BitmapFont, CharactersWithoutAGlyphGetTheHollowBox) {
  const BitmapFont::Glyph& missing = BitmapFont::missing_glyph();
  for (const char character : {'\0', '\t', '\n', '\x1f', '\x7f', '\x80', '\xc3', '\xff'}) {
    EXPECT_FALSE(BitmapFont::has_glyph(character)) << int(character);
    EXPECT_EQ(&BitmapFont::glyph(character), &missing) << int(character);
  }
  // A closed frame of the cell's width over the capitals' height.
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < BitmapFont::kGlyphWidth; ++x) {
      const bool edge = x == 0 || y == 0 || x == BitmapFont::kGlyphWidth - 1 || y == 6;
      EXPECT_EQ(BitmapFont::is_set(missing, x, y), edge) << x << "," << y;
    }
}

TEST(BitmapFont, TextWidthIsOneAdvancePerByteLessTheLastGap) {
  EXPECT_EQ(BitmapFont::text_width(""), 0);
  EXPECT_EQ(BitmapFont::text_width("A"), BitmapFont::kGlyphWidth);
  EXPECT_EQ(BitmapFont::text_width("t 17"), 3 * BitmapFont::kAdvance + BitmapFont::kGlyphWidth);
  EXPECT_EQ(BitmapFont::text_width("caf\xc3\xa9"), BitmapFont::text_width("cafe?"));
}

}  // namespace
}  // namespace nsr::render
