// The RGB8 image (see image.h).

#include "render/image.h"

#include <stdexcept>
#include <string>

namespace nsr::render {

Image::Image(int width_px, int height_px) : width(width_px), height(height_px) {
  if (width_px < 0 || height_px < 0)
    throw std::invalid_argument("Image: negative size " + std::to_string(width_px) + "x" +
                                std::to_string(height_px));
  rgb.assign(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px) * 3, 0);
}

}  // namespace nsr::render
