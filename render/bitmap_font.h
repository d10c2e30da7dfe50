#pragma once
// A small fixed-width bitmap font of this project's own design for text drawn on the CPU into
// images (video captions): 5x9-pixel glyphs for the 95 printable ASCII characters, seven rows
// above the baseline (capitals and digits) and two below (descenders of g j p q y , ;).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace nsr::render {

// The font: glyph bitmaps as compile-time data (render/bitmap_font.cpp), looked up by character.
class BitmapFont {
 public:
  // ------------------------------------------------------------------ metrics (font pixels)
  static constexpr int kGlyphWidth = 5;   // columns a glyph may set
  static constexpr int kGlyphHeight = 9;  // rows of a glyph: 7 above the baseline, 2 below
  static constexpr int kAdvance = 6;      // columns from one character to the next (1 blank)

  // One glyph: row y (0 at the top) has bit (kGlyphWidth - 1 - x) set where column x is drawn.
  using Glyph = std::array<std::uint8_t, kGlyphHeight>;

  // ------------------------------------------------------------------ glyphs
  // Whether `character` has a glyph of its own: printable ASCII, ' ' (0x20) to '~' (0x7e).
  static constexpr bool has_glyph(char character) {
    const auto code = static_cast<unsigned char>(character);
    return code >= 0x20 && code <= 0x7e;
  }
  // The glyph of `character`; characters without one (control characters, DEL, bytes of
  // UTF-8 sequences) all get missing_glyph(), so any byte string draws deterministically with
  // one advance per byte.
  static const Glyph& glyph(char character);
  // The hollow box drawn for characters without a glyph.
  static const Glyph& missing_glyph();
  // Whether pixel (x, y) of `glyph` is drawn (x in [0, kGlyphWidth), y in [0, kGlyphHeight)).
  static constexpr bool is_set(const Glyph& glyph, int x, int y) {
    return ((glyph[static_cast<std::size_t>(y)] >> (kGlyphWidth - 1 - x)) & 1) != 0;
  }

  // ------------------------------------------------------------------ layout
  // Width of `text` in font pixels: kAdvance per character, less the trailing blank column
  // (0 for empty text).
  static constexpr long long text_width(std::string_view text) {
    return text.empty() ? 0
                        : static_cast<long long>(text.size()) * kAdvance - (kAdvance - kGlyphWidth);
  }
};

}  // namespace nsr::render
