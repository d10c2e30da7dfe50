// The PNG writer (see png_writer.h), with libpng's simplified API.

#include "render/png_writer.h"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace nsr::render {

void write_png(const Image& image, const std::string& path) {
  if (image.width < 1 || image.height < 1)
    throw std::invalid_argument("write_png: empty image for " + path);
  if (image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::invalid_argument("write_png: image buffer of wrong size for " + path);

  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;

  const std::string temporary = path + ".tmp";
  errno = 0;
  const int ok = png_image_write_to_file(&png, temporary.c_str(), 0, image.rgb.data(),
                                         image.width * 3, nullptr);
  if (!ok) {
    // libpng says only "Write Error" when a write fails (a full disk): add the system's reason.
    const int error = errno;
    std::string message = png.message;
    if (error != 0 && message.find(std::strerror(error)) == std::string::npos)
      message += std::string(" (") + std::strerror(error) + ")";
    png_image_free(&png);
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot write PNG '" + path + "': " + message);
  }
  png_image_free(&png);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot write PNG '" + path + "': rename failed: " + reason);
  }
}

}  // namespace nsr::render
