#pragma once
// Writes RGB8 images as PNG files (libpng).

#include <string>

#include "render/image.h"

namespace nsr::render {

// Writes `image` to `path` as an 8-bit RGB PNG through io::AtomicFileWriter (a temporary file
// beside it, synced and renamed into place), so a failure leaves `path` untouched. Throws
// std::runtime_error with one line naming the file and the reason ("cannot write PNG 'F': Write
// Error (File too large)") on failure, std::invalid_argument on an empty image or one whose
// buffer has the wrong size.
void write_png(const Image& image, const std::string& path);

}  // namespace nsr::render
