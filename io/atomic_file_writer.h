#pragma once
// The project's one crash-consistent file writer. Every whole file the project writes
// (checkpoints, PNGs, MP4s, config.yaml, metadata.yaml, the progress.csv a resume rewrites,
// `nsr plot`'s figures and tables, `nsr rollout --out`, the campaign's copies) goes through it:
//
//   1. a temporary file is created in the target's own folder (so that the rename stays on one
//      file system) under a name no other writer uses (temporary_name below), exclusively
//      (O_EXCL), with the permissions a new file gets (0666 less the umask);
//   2. the caller writes it: through file() (a FILE*, e.g. for libpng), stream() (a
//      std::ostream), or by name through temporary_path() (a program or library that opens
//      files itself, e.g. FFmpeg, matplotlib; it must write into that file, not replace it);
//   3. commit(): flush, fsync of the file, rename over the target, fsync of the folder.
//
// So the target is, at every moment and after a crash or power loss, either the old file or
// the complete new one. A writer destroyed without commit() (an exception on the way) removes
// its temporary file and leaves the old target as it was. Every failure is a std::runtime_error
// with one line naming the target and the reason (strerror): "cannot write 'F': File too large".
// A write that fails (ENOSPC, EFBIG past `ulimit -f`, a read-only folder) never touches the old
// target. A process killed mid-write leaves its temporary file; is_temporary_name() tells such
// names (a resumed run removes them, experiments/training_run.cpp).

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace nsr::io {

class StdioStreamBuffer;

// A file written in full or not at all (see above). Not copyable or movable (its FILE* refers
// to it); one thread at a time.
class AtomicFileWriter {
 public:
  // Creates the temporary file for `target`. `description` (e.g. "PNG", "checkpoint") goes
  // before the name in error messages: "cannot write PNG 'F': ...". Throws std::runtime_error
  // naming `target` when it is no file name or a folder, or the temporary file cannot be
  // created (a missing or read-only folder: "cannot write 'F': cannot create a temporary file
  // in '<folder>': No such file or directory").
  explicit AtomicFileWriter(std::filesystem::path target, std::string description = "");
  // Removes the temporary file unless commit() renamed it; never throws.
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  // A stdio stream on the temporary file (buffered, seekable). A failed write is remembered
  // (write_error()) and makes commit() throw, so callers need not check every fwrite.
  std::FILE* file() { return file_; }
  // A std::ostream on the same FILE* (made on first use, buffered on its own: flush it before
  // writing through file() again).
  std::ostream& stream();
  // The temporary file, for code that opens files by name.
  const std::filesystem::path& temporary_path() const { return temporary_; }
  // The file commit() produces.
  const std::filesystem::path& target_path() const { return target_; }
  // The errno of the first write through file() or stream() that failed; 0 while none did.
  int write_error() const { return write_error_; }
  // The one-line message of this writer's errors: "cannot write [<description> ]'<target>':
  // <reason>".
  std::string error_message(std::string_view reason) const;

  // Passes what stream() and file() buffer on to the temporary file (not to the disk), e.g. for
  // another program that reads it by name before commit(). Throws std::runtime_error
  // (error_message) when a write failed.
  void flush();
  // Flushes stream() and file(), fsyncs the temporary file, closes it, renames it over the
  // target and fsyncs the folder. Throws std::runtime_error (error_message) when any write
  // failed or any of these steps fails; before the rename the target is then untouched (and the
  // destructor removes the temporary file); a failed fsync of the folder after the rename is
  // reported too (the new file is in place but not known to be on disk). Throws also when
  // called a second time.
  void commit();

  // The temporary file's name for `target` from process `pid`, its writer number `number`:
  // "<folder>/.<stem>.tmp-<pid>-<number><extension>", e.g. ".checkpoint.tmp-4242-0.ckpt" for
  // "checkpoint.ckpt" (hidden; the extension kept, so that tools that infer the format from the
  // name, like matplotlib, write the right one).
  static std::filesystem::path temporary_name(const std::filesystem::path& target, std::int64_t pid,
                                              std::uint64_t number);
  // Whether the file name `name` (no folder) is one temporary_name() makes.
  static bool is_temporary_name(std::string_view name);

 private:
  // Throws std::runtime_error(error_message(reason)).
  [[noreturn]] void fail(std::string_view reason) const;
  // The target's folder ("." for a bare file name).
  std::filesystem::path folder() const;
  // Writes `size` bytes at `data` to the file (the FILE*'s write function); returns how many
  // were written, fewer on an error (its errno kept in write_error_).
  std::size_t write_through(const char* data, std::size_t size);

  // The FILE*'s functions (fopencookie), with the writer as their cookie.
  struct StdioFunctions;

  std::filesystem::path target_;               // the file to produce
  std::filesystem::path temporary_;            // where it is written until commit()
  std::string description_;                    // what the file is, for messages ("" if none)
  int descriptor_ = -1;                        // open on temporary_ until commit()
  std::FILE* file_ = nullptr;                  // stdio stream over descriptor_
  std::unique_ptr<StdioStreamBuffer> buffer_;  // stream()'s buffer (null until first used)
  std::unique_ptr<std::ostream> stream_;       // stream() (null until first used)
  int write_error_ = 0;                        // errno of the first failed write
  bool committing_ = false;                    // commit() was called
  bool renamed_ = false;                       // the temporary file is the target now
};

// Writes `text` to `path` through an AtomicFileWriter: the file is either the old one or the
// complete new one. Throws std::runtime_error naming the file.
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

}  // namespace nsr::io
