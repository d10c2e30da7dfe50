// Episode videos: MP4 files of H.264 (yuv420p) written from Images (render/image.h) through
// FFmpeg's libraries (libavformat, libavcodec, libswscale), and a probe that decodes a video
// back to check it.
#pragma once

#include <memory>
#include <string>

#include "render/image.h"

namespace nsr::io {
class AtomicFileWriter;
}  // namespace nsr::io

namespace nsr::render {

// Writes an MP4 (H.264, yuv420p, constant frame rate) one frame per add_frame() call. The video
// goes into the temporary file of an io::AtomicFileWriter (FFmpeg opens it by name), which is
// renamed over the video's name only once the video is complete, so a failure or a missing
// finish() never leaves a broken file there. Output is bit-exact: the same frames give the same
// bytes (one encoder thread, no version strings or timestamps). The encoder is libx264 when
// present, else the first H.264 encoder FFmpeg has. All errors are std::runtime_error with a
// one-line message naming the video (the writer's target, never its temporary file) and, where
// any, FFmpeg's error.
class VideoEncoder {
 public:
  // Writes the video `path` through a writer of its own, which finish() commits. width and
  // height must be positive and even (yuv420p); fps must be positive. Throws
  // std::runtime_error otherwise or if the file or FFmpeg fails.
  VideoEncoder(const std::string& path, int width, int height, int fps = 25);
  // Writes the video into `file`'s temporary file and names file.target_path() in its errors;
  // finish() completes the video and leaves file.commit() to the caller (so that several
  // videos can appear together). `file` must outlive the encoder.
  VideoEncoder(io::AtomicFileWriter& file, int width, int height, int fps = 25);
  // Abandons an unfinished video: closes the file, whose writer removes it; never throws.
  ~VideoEncoder();

  VideoEncoder(const VideoEncoder&) = delete;             // owns FFmpeg state: not copyable
  VideoEncoder& operator=(const VideoEncoder&) = delete;  // owns FFmpeg state: not copyable

  // Encodes one frame (shown for 1/fps seconds). Its size must be the video's, its rgb
  // width * height * 3 bytes. Throws std::runtime_error if not, after finish(), or on failure.
  void add_frame(const Image& frame);

  // Flushes the encoder, writes the MP4 trailer and closes the file; with a writer of its own
  // also commits it (the video is then in place). Throws std::runtime_error on failure (the
  // video is then abandoned) or if called twice.
  void finish();

  // The number of frames added so far.
  int frame_count() const;

  // The name of the H.264 encoder in use ("libx264" normally).
  std::string encoder_name() const;

 private:
  // Checks the size and rate; throws std::runtime_error naming path_.
  void check_settings(int width, int height, int fps) const;
  // Opens the encoder and the file (file_'s temporary file) and writes the MP4 header.
  void open(int width, int height, int fps);
  // Drops the FFmpeg state (closing the file) and a writer of its own (removing the file).
  void abandon();

  struct State;                                     // the FFmpeg contexts (kept out of this header)
  std::unique_ptr<State> state_;                    // null after finish()
  std::unique_ptr<io::AtomicFileWriter> own_file_;  // the path constructor's writer
  io::AtomicFileWriter* file_ = nullptr;            // where the video goes
  std::string path_;                                // the video's name, for messages
  int frame_count_ = 0;                             // frames added so far
  std::string encoder_name_;                        // the encoder's FFmpeg name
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
