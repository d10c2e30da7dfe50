#pragma once
// The FFmpeg functions of render/video_encoder, taken at run time from libavcodec, libavformat,
// libswscale and libavutil (dlopen) on the first video written or probed, so that a process that
// never encodes a video never loads FFmpeg and its codecs (x265, aom, SVT-AV1, ...). FFmpeg's
// headers still give the types; the sonames follow their version macros.

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <string>

namespace nsr::render {

// X-macro list of (library, function) of every FFmpeg function used; library is the one that
// exports it: avcodec, avformat, swscale or avutil.
#define NSR_FFMPEG_FUNCTIONS(X)               \
  X(avcodec, av_packet_alloc)                 \
  X(avcodec, av_packet_free)                  \
  X(avcodec, av_packet_rescale_ts)            \
  X(avcodec, av_packet_unref)                 \
  X(avcodec, avcodec_alloc_context3)          \
  X(avcodec, avcodec_find_encoder)            \
  X(avcodec, avcodec_find_encoder_by_name)    \
  X(avcodec, avcodec_free_context)            \
  X(avcodec, avcodec_get_name)                \
  X(avcodec, avcodec_open2)                   \
  X(avcodec, avcodec_parameters_from_context) \
  X(avcodec, avcodec_parameters_to_context)   \
  X(avcodec, avcodec_receive_frame)           \
  X(avcodec, avcodec_receive_packet)          \
  X(avcodec, avcodec_send_frame)              \
  X(avcodec, avcodec_send_packet)             \
  X(avformat, av_find_best_stream)            \
  X(avformat, av_interleaved_write_frame)     \
  X(avformat, av_read_frame)                  \
  X(avformat, av_write_trailer)               \
  X(avformat, avformat_alloc_output_context2) \
  X(avformat, avformat_close_input)           \
  X(avformat, avformat_find_stream_info)      \
  X(avformat, avformat_free_context)          \
  X(avformat, avformat_new_stream)            \
  X(avformat, avformat_open_input)            \
  X(avformat, avformat_write_header)          \
  X(avformat, avio_closep)                    \
  X(avformat, avio_open)                      \
  X(swscale, sws_freeContext)                 \
  X(swscale, sws_getContext)                  \
  X(swscale, sws_scale)                       \
  X(avutil, av_frame_alloc)                   \
  X(avutil, av_frame_free)                    \
  X(avutil, av_frame_get_buffer)              \
  X(avutil, av_frame_make_writable)           \
  X(avutil, av_frame_unref)                   \
  X(avutil, av_get_pix_fmt_name)              \
  X(avutil, av_log_get_level)                 \
  X(avutil, av_log_set_level)                 \
  X(avutil, av_opt_set)                       \
  X(avutil, av_strerror)

// Pointers to the FFmpeg functions, one member per function of NSR_FFMPEG_FUNCTIONS named as
// the function (ffmpeg.avcodec_open2(...)); all non-null in the table ffmpeg_library() returns.
struct FfmpegLibrary {
#define NSR_FFMPEG_DECLARE(library, function) decltype(&::function) function = nullptr;
  NSR_FFMPEG_FUNCTIONS(NSR_FFMPEG_DECLARE)
#undef NSR_FFMPEG_DECLARE
};

// The sonames dlopen'ed, from the version macros of the FFmpeg headers built against (Debian
// 12: libavcodec.so.59, libavformat.so.59, libswscale.so.6, libavutil.so.57).
struct FfmpegSonames {
  std::string avcodec;   // libavcodec.so.<LIBAVCODEC_VERSION_MAJOR>
  std::string avformat;  // libavformat.so.<LIBAVFORMAT_VERSION_MAJOR>
  std::string swscale;   // libswscale.so.<LIBSWSCALE_VERSION_MAJOR>
  std::string avutil;    // libavutil.so.<LIBAVUTIL_VERSION_MAJOR>
};

// The sonames of the FFmpeg libraries this build loads.
FfmpegSonames ffmpeg_sonames();

// The process's FFmpeg functions, loaded on the first call (thread-safe). Throws
// std::runtime_error with one line ("cannot load libavcodec.so.59 (needed to encode and decode
// videos): ...") when a library or one of the functions is missing; a later call tries again.
const FfmpegLibrary& ffmpeg_library();

}  // namespace nsr::render
