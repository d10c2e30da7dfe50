// The FFmpeg functions loaded at run time (see ffmpeg_library.h).

#include "render/ffmpeg_library.h"

extern "C" {
#include <libavcodec/version.h>
#include <libavformat/version.h>
#include <libavutil/version.h>
#include <libswscale/version.h>
}

#include "render/shared_library.h"

namespace nsr::render {
namespace {

// What the FFmpeg libraries are needed for, in their load errors.
constexpr const char* kFfmpegPurpose = "encode and decode videos";

// "lib<name>.so.<major>": the soname of an FFmpeg library of that major version.
std::string ffmpeg_soname(const char* name, int major) {
  return "lib" + std::string(name) + ".so." + std::to_string(major);
}

// Opens the four libraries (libavutil first: the others depend on it) and takes every function
// of the table from the library that exports it.
FfmpegLibrary load_ffmpeg_library() {
  const FfmpegSonames sonames = ffmpeg_sonames();
  const SharedLibrary avutil(sonames.avutil, kFfmpegPurpose);
  const SharedLibrary swscale(sonames.swscale, kFfmpegPurpose);
  const SharedLibrary avcodec(sonames.avcodec, kFfmpegPurpose);
  const SharedLibrary avformat(sonames.avformat, kFfmpegPurpose);
  FfmpegLibrary functions;
#define NSR_FFMPEG_RESOLVE(library, function) library.resolve(functions.function, #function);
  NSR_FFMPEG_FUNCTIONS(NSR_FFMPEG_RESOLVE)
#undef NSR_FFMPEG_RESOLVE
  return functions;
}

}  // namespace

FfmpegSonames ffmpeg_sonames() {
  return FfmpegSonames{ffmpeg_soname("avcodec", LIBAVCODEC_VERSION_MAJOR),
                       ffmpeg_soname("avformat", LIBAVFORMAT_VERSION_MAJOR),
                       ffmpeg_soname("swscale", LIBSWSCALE_VERSION_MAJOR),
                       ffmpeg_soname("avutil", LIBAVUTIL_VERSION_MAJOR)};
}

const FfmpegLibrary& ffmpeg_library() {
  static const FfmpegLibrary functions = load_ffmpeg_library();
  return functions;
}

}  // namespace nsr::render
