// Episode videos: MP4 files of H.264 (yuv420p) written from Images (render/image.h) through
// FFmpeg's libraries (libavformat, libavcodec, libswscale), and a probe that decodes a video
// back to check it.
#pragma once

#include <memory>
#include <string>

#include "render/image.h"

namespace nsr::render {

// Writes an MP4 (H.264, yuv420p, constant frame rate) one frame per add_frame() call. The video
// goes to a temporary file beside `path` ("<path>.partial") that finish() renames to `path`, so a
// failure or a missing finish() never leaves a broken file at `path`. Output is bit-exact: the
// same frames give the same bytes (one encoder thread, no version strings or timestamps). The
// encoder is libx264 when present, else the first H.264 encoder FFmpeg has. All errors are
// std::runtime_error with a one-line message naming the file and, where any, FFmpeg's error.
class VideoEncoder {
 public:
  // Opens the temporary file and the encoder. width and height must be positive and even
  // (yuv420p); fps must be positive. Throws std::runtime_error otherwise or if FFmpeg fails.
  VideoEncoder(const std::string& path, int width, int height, int fps = 25);
  // Abandons an unfinished video: closes and removes the temporary file; never throws.
  ~VideoEncoder();

  VideoEncoder(const VideoEncoder&) = delete;             // owns FFmpeg state: not copyable
  VideoEncoder& operator=(const VideoEncoder&) = delete;  // owns FFmpeg state: not copyable

  // Encodes one frame (shown for 1/fps seconds). Its size must be the video's, its rgb
  // width * height * 3 bytes. Throws std::runtime_error if not, after finish(), or on failure.
  void add_frame(const Image& frame);

  // Flushes the encoder, writes the MP4 trailer and renames the temporary file to `path`.
  // Throws std::runtime_error on failure (the temporary file is then removed) or if called twice.
  void finish();

  // The number of frames added so far.
  int frame_count() const;

  // The name of the H.264 encoder in use ("libx264" normally).
  std::string encoder_name() const;

 private:
  struct State;                   // the FFmpeg contexts (kept out of this header)
  std::unique_ptr<State> state_;  // null after finish()
  std::string path_;              // the final file
  std::string temporary_path_;    // where the video is written until finish()
  int frame_count_ = 0;           // frames added so far
  std::string encoder_name_;      // the encoder's FFmpeg name
};

// What probe_video() finds in a video file.
struct VideoInfo {
  int frame_count = 0;       // frames decoded (every frame is decoded, not estimated)
  double fps = 0.0;          // the video stream's average frame rate (frames per second)
  int width = 0;             // pixels per row
  int height = 0;            // rows
  std::string codec;         // FFmpeg's codec name, e.g. "h264"
  std::string pixel_format;  // FFmpeg's pixel format name, e.g. "yuv420p"
};

// Opens `path` with libavformat, decodes its best video stream to the end with libavcodec and
// reports what it found. Throws std::runtime_error naming the file and FFmpeg's error if the
// file cannot be opened, has no video stream or does not decode.
VideoInfo probe_video(const std::string& path);

}  // namespace nsr::render
