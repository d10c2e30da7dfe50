// VideoEncoder and probe_video on FFmpeg's libraries: libswscale converts RGB24 to YUV420P,
// libavcodec encodes H.264 (libx264 when present), libavformat muxes MP4. Every FFmpeg function
// is called through ffmpeg_library() (render/ffmpeg_library.h), which loads the libraries on the
// first video.

#include "render/video_encoder.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <cerrno>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "io/atomic_file_writer.h"
#include "render/ffmpeg_library.h"

namespace nsr::render {
namespace {

// FFmpeg's text for the error code `code` (av_strerror).
std::string ffmpeg_error(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  if (ffmpeg_library().av_strerror(code, text, sizeof(text)) < 0) {
    std::snprintf(text, sizeof(text), "FFmpeg error %d", code);
  }
  return text;
}

// A one-line runtime_error: "<what> '<path>'[: <FFmpeg's error>]".
std::runtime_error error(const std::string& what, const std::string& path, int code = 0) {
  std::string message = what + " '" + path + "'";
  if (code != 0) message += ": " + ffmpeg_error(code);
  return std::runtime_error(message);
}

// Deleters for the FFmpeg objects held in unique_ptrs.
struct CodecContextDeleter {
  void operator()(AVCodecContext* context) const {
    ffmpeg_library().avcodec_free_context(&context);
  }
};
struct FrameDeleter {
  void operator()(AVFrame* frame) const { ffmpeg_library().av_frame_free(&frame); }
};
struct PacketDeleter {
  void operator()(AVPacket* packet) const { ffmpeg_library().av_packet_free(&packet); }
};
struct SwsDeleter {
  void operator()(SwsContext* context) const { ffmpeg_library().sws_freeContext(context); }
};
struct InputDeleter {
  void operator()(AVFormatContext* context) const {
    ffmpeg_library().avformat_close_input(&context);
  }
};

// The H.264 encoder to use: libx264, else the first FFmpeg registers for AV_CODEC_ID_H264.
const AVCodec* find_h264_encoder(const std::string& path) {
  const FfmpegLibrary& ffmpeg = ffmpeg_library();
  if (const AVCodec* codec = ffmpeg.avcodec_find_encoder_by_name("libx264")) return codec;
  if (const AVCodec* codec = ffmpeg.avcodec_find_encoder(AV_CODEC_ID_H264)) return codec;
  throw error("VideoEncoder: this FFmpeg has no H.264 encoder (libx264 or other) to write", path);
}

}  // namespace

// The FFmpeg state of one video being written.
struct VideoEncoder::State {
  AVFormatContext* format = nullptr;  // the MP4 muxer (owns its AVIOContext)
  AVStream* stream = nullptr;         // the video stream, owned by format
  std::unique_ptr<AVCodecContext, CodecContextDeleter> codec;  // the H.264 encoder
  std::unique_ptr<AVFrame, FrameDeleter> frame;                // the YUV420P frame being encoded
  std::unique_ptr<AVPacket, PacketDeleter> packet;             // encoded data on its way out
  std::unique_ptr<SwsContext, SwsDeleter> scaler;              // RGB24 -> YUV420P
  bool header_written = false;                                 // avformat_write_header succeeded

  // Closes the file (without a trailer) and frees the muxer.
  ~State() {
    const FfmpegLibrary& ffmpeg = ffmpeg_library();
    if (format != nullptr) {
      if (format->pb != nullptr) ffmpeg.avio_closep(&format->pb);
      ffmpeg.avformat_free_context(format);
    }
  }

  // Sends `input` (null: flush) to the encoder and writes every packet it returns.
  void encode(const AVFrame* input, const std::string& path) {
    const FfmpegLibrary& ffmpeg = ffmpeg_library();
    int result = ffmpeg.avcodec_send_frame(codec.get(), input);
    if (result < 0) throw error("VideoEncoder: cannot encode a frame of", path, result);
    while (true) {
      result = ffmpeg.avcodec_receive_packet(codec.get(), packet.get());
      if (result == AVERROR(EAGAIN) || result == AVERROR_EOF) return;
      if (result < 0) throw error("VideoEncoder: cannot encode a frame of", path, result);
      ffmpeg.av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      result = ffmpeg.av_interleaved_write_frame(format, packet.get());  // unrefs the packet
      if (result < 0) throw error("VideoEncoder: cannot write a packet to", path, result);
    }
  }
};

VideoEncoder::VideoEncoder(const std::string& path, int width, int height, int fps) : path_(path) {
  check_settings(width, height, fps);
  own_file_ = std::make_unique<io::AtomicFileWriter>(path);
  file_ = own_file_.get();
  open(width, height, fps);
}

VideoEncoder::VideoEncoder(io::AtomicFileWriter& file, int width, int height, int fps)
    : file_(&file), path_(file.target_path().string()) {
  check_settings(width, height, fps);
  open(width, height, fps);
}

void VideoEncoder::check_settings(int width, int height, int fps) const {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    throw std::runtime_error("VideoEncoder: '" + path_ + "': the size " + std::to_string(width) +
                             "x" + std::to_string(height) +
                             " is not positive and even (yuv420p needs even sizes)");
  }
  if (fps <= 0) {
    throw std::runtime_error("VideoEncoder: '" + path_ + "': fps " + std::to_string(fps) +
                             " is not positive");
  }
}

void VideoEncoder::open(int width, int height, int fps) {
  const FfmpegLibrary& ffmpeg = ffmpeg_library();  // loads FFmpeg on the first video
  // libx264 reports its settings and statistics at AV_LOG_INFO for every video: keep FFmpeg's
  // default level from printing them, but leave a level someone set on purpose alone.
  if (ffmpeg.av_log_get_level() == AV_LOG_INFO) ffmpeg.av_log_set_level(AV_LOG_WARNING);
  const AVCodec* encoder = find_h264_encoder(path_);
  encoder_name_ = encoder->name;
  auto state = std::make_unique<State>();

  int result = ffmpeg.avformat_alloc_output_context2(&state->format, nullptr, "mp4", nullptr);
  if (result < 0 || state->format == nullptr) {
    throw error("VideoEncoder: cannot create an MP4 muxer for", path_, result);
  }
  state->format->flags |= AVFMT_FLAG_BITEXACT;  // no library versions in the file

  state->codec.reset(ffmpeg.avcodec_alloc_context3(encoder));
  if (!state->codec) throw error("VideoEncoder: cannot allocate an encoder for", path_);
  AVCodecContext* codec = state->codec.get();
  codec->width = width;
  codec->height = height;
  codec->pix_fmt = AV_PIX_FMT_YUV420P;
  codec->time_base = AVRational{1, fps};
  codec->framerate = AVRational{fps, 1};
  codec->gop_size = 2 * fps;
  codec->thread_count = 1;  // deterministic output
  codec->flags |= AV_CODEC_FLAG_BITEXACT;
  if (state->format->oformat->flags & AVFMT_GLOBALHEADER) {
    codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  }
  if (encoder_name_ == "libx264") {
    ffmpeg.av_opt_set(codec->priv_data, "preset", "veryfast", 0);
    ffmpeg.av_opt_set(codec->priv_data, "crf", "23", 0);
  }
  result = ffmpeg.avcodec_open2(codec, encoder, nullptr);
  if (result < 0) {
    throw error("VideoEncoder: cannot open the " + encoder_name_ + " encoder for", path_, result);
  }

  state->stream = ffmpeg.avformat_new_stream(state->format, nullptr);
  if (state->stream == nullptr) throw error("VideoEncoder: cannot add a video stream to", path_);
  state->stream->time_base = codec->time_base;
  state->stream->avg_frame_rate = codec->framerate;
  state->stream->r_frame_rate = codec->framerate;
  result = ffmpeg.avcodec_parameters_from_context(state->stream->codecpar, codec);
  if (result < 0) throw error("VideoEncoder: cannot set the stream parameters of", path_, result);

  state->frame.reset(ffmpeg.av_frame_alloc());
  state->packet.reset(ffmpeg.av_packet_alloc());
  if (!state->frame || !state->packet) throw error("VideoEncoder: out of memory for", path_);
  state->frame->format = AV_PIX_FMT_YUV420P;
  state->frame->width = width;
  state->frame->height = height;
  result = ffmpeg.av_frame_get_buffer(state->frame.get(), 0);
  if (result < 0) throw error("VideoEncoder: cannot allocate a frame for", path_, result);

  state->scaler.reset(ffmpeg.sws_getContext(
      width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
      SWS_BILINEAR | SWS_BITEXACT | SWS_ACCURATE_RND, nullptr, nullptr, nullptr));
  if (!state->scaler) throw error("VideoEncoder: cannot create the RGB24 to YUV420P scaler", path_);

  // FFmpeg opens the writer's temporary file by name and writes into it (io/atomic_file_writer.h).
  const std::string temporary = file_->temporary_path().string();
  result = ffmpeg.avio_open(&state->format->pb, temporary.c_str(), AVIO_FLAG_WRITE);
  if (result < 0) throw error("VideoEncoder: cannot open for writing", path_, result);
  result = ffmpeg.avformat_write_header(state->format, nullptr);
  if (result < 0) throw error("VideoEncoder: cannot write the MP4 header of", path_, result);
  state->header_written = true;
  state_ = std::move(state);
}

VideoEncoder::~VideoEncoder() { abandon(); }

void VideoEncoder::abandon() {
  state_.reset();  // closes the file first ...
  if (own_file_) {
    file_ = nullptr;
    own_file_.reset();  // ... then a writer of its own removes it (another's does when destroyed)
  }
}

void VideoEncoder::add_frame(const Image& frame) {
  const FfmpegLibrary& ffmpeg = ffmpeg_library();
  if (!state_) throw error("VideoEncoder: add_frame after finish() (or a failure) for", path_);
  const AVCodecContext* codec = state_->codec.get();
  if (frame.width != codec->width || frame.height != codec->height) {
    throw std::runtime_error("VideoEncoder: '" + path_ + "': a " + std::to_string(frame.width) +
                             "x" + std::to_string(frame.height) + " frame for a " +
                             std::to_string(codec->width) + "x" + std::to_string(codec->height) +
                             " video");
  }
  const std::size_t expected = static_cast<std::size_t>(frame.width) * frame.height * 3;
  if (frame.rgb.size() != expected) {
    throw std::runtime_error("VideoEncoder: '" + path_ + "': a frame of " +
                             std::to_string(frame.rgb.size()) + " bytes, not " +
                             std::to_string(expected) + " (width * height * 3)");
  }
  try {
    AVFrame* yuv = state_->frame.get();
    int result = ffmpeg.av_frame_make_writable(yuv);  // the encoder may still hold the last buffer
    if (result < 0) throw error("VideoEncoder: cannot reuse a frame buffer for", path_, result);
    const std::uint8_t* source[1] = {frame.rgb.data()};
    const int source_stride[1] = {frame.width * 3};
    ffmpeg.sws_scale(state_->scaler.get(), source, source_stride, 0, frame.height, yuv->data,
                     yuv->linesize);
    yuv->pts = frame_count_;
    state_->encode(yuv, path_);
    ++frame_count_;
  } catch (...) {
    abandon();
    throw;
  }
}

void VideoEncoder::finish() {
  const FfmpegLibrary& ffmpeg = ffmpeg_library();
  if (!state_) throw error("VideoEncoder: finish() called twice (or after a failure) for", path_);
  try {
    state_->encode(nullptr, path_);
    int result = ffmpeg.av_write_trailer(state_->format);
    if (result < 0) throw error("VideoEncoder: cannot write the MP4 trailer of", path_, result);
    result = ffmpeg.avio_closep(&state_->format->pb);
    if (result < 0) throw error("VideoEncoder: cannot close", path_, result);
    state_.reset();
    if (own_file_) own_file_->commit();  // fsync, rename into place, fsync of the folder
  } catch (...) {
    abandon();
    throw;
  }
  if (own_file_) {
    file_ = nullptr;
    own_file_.reset();
  }
}

int VideoEncoder::frame_count() const { return frame_count_; }

std::string VideoEncoder::encoder_name() const { return encoder_name_; }

VideoInfo probe_video(const std::string& path) {
  const FfmpegLibrary& ffmpeg = ffmpeg_library();  // loads FFmpeg on the first video
  AVFormatContext* raw_input = nullptr;
  int result = ffmpeg.avformat_open_input(&raw_input, path.c_str(), nullptr, nullptr);
  if (result < 0) throw error("probe_video: cannot open", path, result);
  std::unique_ptr<AVFormatContext, InputDeleter> input(raw_input);
  result = ffmpeg.avformat_find_stream_info(input.get(), nullptr);
  if (result < 0) throw error("probe_video: cannot read the streams of", path, result);
  const AVCodec* decoder = nullptr;
  const int index =
      ffmpeg.av_find_best_stream(input.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (index < 0) throw error("probe_video: no decodable video stream in", path, index);
  const AVStream* stream = input->streams[index];

  std::unique_ptr<AVCodecContext, CodecContextDeleter> codec(
      ffmpeg.avcodec_alloc_context3(decoder));
  if (!codec) throw error("probe_video: cannot allocate a decoder for", path);
  result = ffmpeg.avcodec_parameters_to_context(codec.get(), stream->codecpar);
  if (result < 0) throw error("probe_video: cannot set up the decoder for", path, result);
  codec->thread_count = 1;
  result = ffmpeg.avcodec_open2(codec.get(), decoder, nullptr);
  if (result < 0) throw error("probe_video: cannot open the decoder for", path, result);

  VideoInfo info;
  info.width = stream->codecpar->width;
  info.height = stream->codecpar->height;
  info.codec = ffmpeg.avcodec_get_name(stream->codecpar->codec_id);
  const char* format_name =
      ffmpeg.av_get_pix_fmt_name(static_cast<AVPixelFormat>(stream->codecpar->format));
  info.pixel_format = format_name != nullptr ? format_name : "unknown";
  const AVRational rate =
      stream->avg_frame_rate.num != 0 ? stream->avg_frame_rate : stream->r_frame_rate;
  info.fps = rate.den != 0 ? av_q2d(rate) : 0.0;

  std::unique_ptr<AVPacket, PacketDeleter> packet(ffmpeg.av_packet_alloc());
  std::unique_ptr<AVFrame, FrameDeleter> frame(ffmpeg.av_frame_alloc());
  if (!packet || !frame) throw error("probe_video: out of memory for", path);
  // Receives every frame the decoder has ready; true once it reports the end of the stream.
  auto drain = [&]() {
    while (true) {
      const int received = ffmpeg.avcodec_receive_frame(codec.get(), frame.get());
      if (received == AVERROR(EAGAIN)) return false;
      if (received == AVERROR_EOF) return true;
      if (received < 0) throw error("probe_video: cannot decode a frame of", path, received);
      ++info.frame_count;
      ffmpeg.av_frame_unref(frame.get());
    }
  };
  while ((result = ffmpeg.av_read_frame(input.get(), packet.get())) >= 0) {
    if (packet->stream_index == index) {
      const int sent = ffmpeg.avcodec_send_packet(codec.get(), packet.get());
      ffmpeg.av_packet_unref(packet.get());
      if (sent < 0) throw error("probe_video: cannot decode a packet of", path, sent);
      drain();
    } else {
      ffmpeg.av_packet_unref(packet.get());
    }
  }
  if (result != AVERROR_EOF) throw error("probe_video: cannot read", path, result);
  result = ffmpeg.avcodec_send_packet(codec.get(), nullptr);  // flush
  if (result < 0) throw error("probe_video: cannot flush the decoder of", path, result);
  drain();
  return info;
}

}  // namespace nsr::render
