// The PNG writer (see png_writer.h), with libpng's simplified API.

#include "render/png_writer.h"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "io/atomic_file_writer.h"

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

  // Into a temporary file beside `path`, renamed over it once complete (io/atomic_file_writer).
  io::AtomicFileWriter file(path, "PNG");
  errno = 0;
  const int ok =
      png_image_write_to_stdio(&png, file.file(), 0, image.rgb.data(), image.width * 3, nullptr);
  if (!ok) {
    // libpng says only "Write Error" when a write fails (a full disk): add the system's reason.
    const int error = file.write_error() != 0 ? file.write_error() : errno;
    std::string message = png.message;
    if (error != 0 && message.find(std::strerror(error)) == std::string::npos)
      message += std::string(" (") + std::strerror(error) + ")";
    png_image_free(&png);
    throw std::runtime_error(file.error_message(message));
  }
  png_image_free(&png);
  file.commit();
}

}  // namespace nsr::render
