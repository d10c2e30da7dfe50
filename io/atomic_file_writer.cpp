// The project's one crash-consistent file writer (see atomic_file_writer.h): a FILE* made with
// glibc's fopencookie over the temporary file's descriptor, so that the errno of a failed
// write is kept for the message whoever wrote (libpng, the checkpoint, a stream).

#include "io/atomic_file_writer.h"

#include <fcntl.h>
#include <stdio_ext.h>
#include <sys/types.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

#include "io/stdio_stream_buffer.h"

namespace nsr::io {

namespace {

// The number of the next writer of this process (temporary_name's second number).
std::atomic<std::uint64_t> next_writer_number{0};

// How many names a writer tries before it gives up: another file holds a name only when a
// killed process of the same pid left it.
constexpr int kNameAttempts = 100;

// Whether `text` is one or more decimal digits.
bool all_digits(std::string_view text) {
  return !text.empty() && text.find_first_not_of("0123456789") == std::string_view::npos;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The FILE*'s functions
// ---------------------------------------------------------------------------------------------

struct AtomicFileWriter::StdioFunctions {
  // Writes through the writer; fewer bytes than `size` mark the FILE* as failed.
  static ssize_t write(void* cookie, const char* data, size_t size) {
    return ssize_t(static_cast<AtomicFileWriter*>(cookie)->write_through(data, size));
  }
  // Moves the descriptor's offset (fseek, ftell).
  static int seek(void* cookie, off64_t* offset, int whence) {
    const off_t result =
        ::lseek(static_cast<AtomicFileWriter*>(cookie)->descriptor_, off_t(*offset), whence);
    if (result < 0) return -1;
    *offset = result;
    return 0;
  }
  // Nothing: the writer closes the descriptor itself.
  static int close(void*) { return 0; }
};

// ---------------------------------------------------------------------------------------------
// AtomicFileWriter
// ---------------------------------------------------------------------------------------------

AtomicFileWriter::AtomicFileWriter(std::filesystem::path target, std::string description)
    : target_(std::move(target)), description_(std::move(description)) {
  if (target_.empty() || !target_.has_filename() || target_.filename() == "." ||
      target_.filename() == "..")
    fail("not a file name");
  std::error_code ec;
  if (std::filesystem::is_directory(target_, ec)) fail("it is a folder");
  for (int attempt = 1;; ++attempt) {
    temporary_ = temporary_name(target_, ::getpid(), next_writer_number.fetch_add(1));
    descriptor_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (descriptor_ >= 0) break;
    const int error = errno;
    if (error != EEXIST || attempt == kNameAttempts)
      fail("cannot create a temporary file in '" + folder().string() +
           "': " + std::strerror(error));
  }
  const cookie_io_functions_t functions{nullptr, &StdioFunctions::write, &StdioFunctions::seek,
                                        &StdioFunctions::close};
  file_ = ::fopencookie(this, "w", functions);
  if (file_ == nullptr) {
    const int error = errno;
    ::close(descriptor_);
    ::unlink(temporary_.c_str());
    fail("cannot open a stream on the temporary file: " + std::string(std::strerror(error)));
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  stream_.reset();
  buffer_.reset();  // passes its bytes on to file_, which drops them
  if (file_ != nullptr) {
    ::__fpurge(file_);  // nothing more is written to a file that is removed anyway
    std::fclose(file_);
  }
  if (descriptor_ >= 0) ::close(descriptor_);
  if (!renamed_) ::unlink(temporary_.c_str());  // best effort; nothing to report from here
}

std::ostream& AtomicFileWriter::stream() {
  if (file_ == nullptr) fail("stream() after commit()");
  if (!stream_) {
    buffer_ = std::make_unique<StdioStreamBuffer>(file_);
    stream_ = std::make_unique<std::ostream>(buffer_.get());
  }
  return *stream_;
}

std::string AtomicFileWriter::error_message(std::string_view reason) const {
  // Appended piece by piece (GCC 12 warns falsely, -Wrestrict, about "text" + a temporary).
  std::string message = "cannot write ";
  if (!description_.empty()) message.append(description_).append(" ");
  message.append("'").append(target_.string()).append("': ").append(reason);
  return message;
}

std::filesystem::path AtomicFileWriter::folder() const {
  return target_.parent_path().empty() ? std::filesystem::path(".") : target_.parent_path();
}

void AtomicFileWriter::fail(std::string_view reason) const {
  throw std::runtime_error(error_message(reason));
}

std::size_t AtomicFileWriter::write_through(const char* data, std::size_t size) {
  std::size_t written = 0;
  while (written < size) {
    const ssize_t result = ::write(descriptor_, data + written, size - written);
    if (result < 0 && errno == EINTR) continue;
    if (result <= 0) {
      if (write_error_ == 0) write_error_ = result < 0 ? errno : EIO;
      errno = write_error_;  // for a caller that reports errno right after its failed fwrite
      break;
    }
    written += std::size_t(result);
  }
  return written;
}

void AtomicFileWriter::flush() {
  if (file_ == nullptr) fail("flush() after commit()");
  const bool stream_good = !stream_ || static_cast<bool>(stream_->flush());
  errno = 0;
  const bool flushed = std::fflush(file_) == 0 && !std::ferror(file_);
  const int flush_error = errno;
  if (write_error_ != 0) fail(std::strerror(write_error_));
  if (!flushed) fail(std::strerror(flush_error != 0 ? flush_error : EIO));
  if (!stream_good) fail("a write to its stream failed");
}

void AtomicFileWriter::commit() {
  if (committing_) fail("commit() called twice");
  committing_ = true;

  // Everything into the file, and the file onto the disk.
  flush();
  stream_.reset();
  buffer_.reset();
  if (::fsync(descriptor_) != 0)
    fail("cannot sync it to disk: " + std::string(std::strerror(errno)));
  std::fclose(file_);  // flushed already; its close function does nothing
  file_ = nullptr;
  const int closed = ::close(descriptor_);
  descriptor_ = -1;
  if (closed != 0) fail("cannot close it: " + std::string(std::strerror(errno)));

  // Into place, and the rename onto the disk.
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const int error = errno;
    fail("cannot rename '" + temporary_.string() + "' over it: " + std::strerror(error));
  }
  renamed_ = true;
  const int folder_descriptor = ::open(folder().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder_descriptor < 0)
    fail("renamed into place, but cannot open its folder to sync it: " +
         std::string(std::strerror(errno)));
  const bool synced = ::fsync(folder_descriptor) == 0;
  const int sync_error = errno;
  ::close(folder_descriptor);
  // EINVAL: a file system that cannot sync folders (it has nothing to sync).
  if (!synced && sync_error != EINVAL)
    fail("renamed into place, but its folder cannot be synced: " +
         std::string(std::strerror(sync_error)));
}

// ---------------------------------------------------------------------------------------------
// The temporary files' names
// ---------------------------------------------------------------------------------------------

std::filesystem::path AtomicFileWriter::temporary_name(const std::filesystem::path& target,
                                                       std::int64_t pid, std::uint64_t number) {
  std::string name = ".";
  name.append(target.stem().string()).append(".tmp-").append(std::to_string(pid));
  name.append("-").append(std::to_string(number)).append(target.extension().string());
  return target.parent_path() / name;
}

bool AtomicFileWriter::is_temporary_name(std::string_view name) {
  // ".<stem>.tmp-<digits>-<digits>" and then nothing or one extension (a dot, no more dots).
  constexpr std::string_view kMark = ".tmp-";
  const std::size_t mark = name.rfind(kMark);
  if (name.size() < 2 || name[0] != '.' || mark == std::string_view::npos || mark < 2) return false;
  std::string_view rest = name.substr(mark + kMark.size());
  const std::size_t extension = rest.find('.');
  if (extension != std::string_view::npos) {
    if (rest.find('.', extension + 1) != std::string_view::npos) return false;
    rest = rest.substr(0, extension);
  }
  const std::size_t dash = rest.find('-');
  return dash != std::string_view::npos && all_digits(rest.substr(0, dash)) &&
         all_digits(rest.substr(dash + 1));
}

// ---------------------------------------------------------------------------------------------
// Whole files from text
// ---------------------------------------------------------------------------------------------

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  AtomicFileWriter file(path);
  std::fwrite(text.data(), 1, text.size(), file.file());  // a failure: commit() throws
  file.commit();
}

}  // namespace nsr::io
