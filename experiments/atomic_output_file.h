#pragma once
// An output file that appears only when complete: written to a temporary file next to the
// target and renamed over it at the end, so a failure never leaves a half-written file or
// clobbers an existing one.

#include <filesystem>
#include <fstream>
#include <string>

namespace nsr::experiments {

// A file written in full or not at all.
class AtomicOutputFile {
 public:
  // Opens a temporary file in the directory of `target`. Throws std::runtime_error naming
  // `target` when it is a directory or the temporary file cannot be created.
  explicit AtomicOutputFile(const std::string& target);
  // Removes the temporary file unless commit() succeeded.
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  // The stream to write to.
  std::ofstream& stream() { return stream_; }
  // The temporary file's name, for a writer that opens files by name (the video encoder): what
  // it leaves there, even a file renamed over it, is what commit() renames to the target.
  const std::filesystem::path& temporary_path() const { return temporary_; }
  // The file it produces.
  const std::filesystem::path& target_path() const { return target_; }
  // Flushes and closes the temporary file and renames it over the target. Throws
  // std::runtime_error naming the target when writing or renaming failed.
  void commit();

 private:
  std::filesystem::path target_;     // the file to produce
  std::filesystem::path temporary_;  // where it is written until commit()
  std::ofstream stream_;             // open on temporary_
  bool committed_ = false;           // true once renamed
};

// Writes `text` to `path` through an AtomicOutputFile: the file is either the old one or the
// complete new one. Throws std::runtime_error naming the file.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace nsr::experiments
