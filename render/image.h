#pragma once
// An 8-bit RGB image, row 0 at the top.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace nsr::render {

// Pixels as R, G, B bytes (sRGB), rows top to bottom, no padding.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3 bytes

  // An image of the given size, all black.
  Image() = default;
  // An image of the given size, all black; throws std::invalid_argument on a negative size.
  Image(int width, int height);

  // The first of the 3 bytes of pixel (x, y) (x right, y down from the top row).
  std::uint8_t* pixel(int x, int y) { return rgb.data() + offset(x, y); }
  // The first of the 3 bytes of pixel (x, y) (x right, y down from the top row).
  const std::uint8_t* pixel(int x, int y) const { return rgb.data() + offset(x, y); }

 private:
  // Byte offset of pixel (x, y).
  std::size_t offset(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
            static_cast<std::size_t>(x)) *
           3;
  }
};

}  // namespace nsr::render
