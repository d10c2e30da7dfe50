// Tests of render/ffmpeg_library: the FFmpeg libraries are not loaded when a process starts,
// only by the first use; they are then loaded by the sonames of the headers built against, and
// every function of the table is there and works.

#include "render/ffmpeg_library.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <string>

#include "tests/render/loaded_libraries.h"

namespace nsr::render {
namespace {

using test_support::shared_library_loaded;

// Whether each FFmpeg library was loaded before main (the dynamic loader's start-up work), read
// during the static initialisation of this test program, before any test can use FFmpeg.
const bool kAvcodecLoadedAtStartUp = shared_library_loaded("libavcodec.so");
const bool kAvformatLoadedAtStartUp = shared_library_loaded("libavformat.so");
const bool kSwscaleLoadedAtStartUp = shared_library_loaded("libswscale.so");
const bool kAvutilLoadedAtStartUp = shared_library_loaded("libavutil.so");

// Whether the library of exactly this soname is loaded (dlopen with RTLD_NOLOAD loads nothing).
bool soname_loaded(const std::string& soname) {
  void* handle = dlopen(soname.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (handle == nullptr) return false;
  dlclose(handle);  // drops the reference RTLD_NOLOAD took
  return true;
}

TEST(FfmpegLibrary, IsNotLoadedAtStartUp) {
  EXPECT_FALSE(kAvcodecLoadedAtStartUp) << "libavcodec is loaded at start-up: is it linked?";
  EXPECT_FALSE(kAvformatLoadedAtStartUp) << "libavformat is loaded at start-up: is it linked?";
  EXPECT_FALSE(kSwscaleLoadedAtStartUp) << "libswscale is loaded at start-up: is it linked?";
  EXPECT_FALSE(kAvutilLoadedAtStartUp) << "libavutil is loaded at start-up: is it linked?";
}

TEST(FfmpegLibrary, TheFirstUseLoadsTheSonamesOfTheHeaders) {
  ffmpeg_library();
  const FfmpegSonames sonames = ffmpeg_sonames();
  for (const std::string& soname :
       {sonames.avcodec, sonames.avformat, sonames.swscale, sonames.avutil}) {
    EXPECT_TRUE(soname_loaded(soname)) << soname;
  }
  EXPECT_EQ(sonames.avcodec, "libavcodec.so." + std::to_string(LIBAVCODEC_VERSION_MAJOR));
  EXPECT_EQ(sonames.avutil, "libavutil.so." + std::to_string(LIBAVUTIL_VERSION_MAJOR));
}

TEST(FfmpegLibrary, TheTableIsCompleteAndLoadedOnce) {
  const FfmpegLibrary& ffmpeg = ffmpeg_library();
#define NSR_FFMPEG_EXPECT_LOADED(library, function) \
  EXPECT_NE(ffmpeg.function, nullptr) << #function " of lib" #library;
  NSR_FFMPEG_FUNCTIONS(NSR_FFMPEG_EXPECT_LOADED)
#undef NSR_FFMPEG_EXPECT_LOADED
  EXPECT_EQ(&ffmpeg_library(), &ffmpeg);
}

TEST(FfmpegLibrary, TheFunctionsWork) {
  const FfmpegLibrary& ffmpeg = ffmpeg_library();
  EXPECT_STREQ(ffmpeg.avcodec_get_name(AV_CODEC_ID_H264), "h264");
  EXPECT_STREQ(ffmpeg.av_get_pix_fmt_name(AV_PIX_FMT_YUV420P), "yuv420p");
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  EXPECT_EQ(ffmpeg.av_strerror(AVERROR_EOF, text, sizeof(text)), 0);
  EXPECT_STREQ(text, "End of file");
}

}  // namespace
}  // namespace nsr::render
