// An output file that appears only when complete (see atomic_output_file.h).

#include "experiments/atomic_output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace nsr::experiments {

AtomicOutputFile::AtomicOutputFile(const std::string& target) : target_(target) {
  std::error_code ec;
  if (target_.empty() || std::filesystem::is_directory(target_, ec)) {
    throw std::runtime_error("cannot write '" + target + "': not a file name");
  }
  // Unique per process, in the same directory so that the rename stays on one file system.
  temporary_ = target_;
  temporary_ += ".tmp-" + std::to_string(::getpid());
  stream_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!stream_) throw std::runtime_error("cannot write '" + target + "': " + std::strerror(errno));
}

AtomicOutputFile::~AtomicOutputFile() {
  if (committed_) return;
  stream_.close();
  std::error_code ec;
  std::filesystem::remove(temporary_, ec);  // best effort; nothing to report from a destructor
}

void AtomicOutputFile::commit() {
  stream_.flush();
  const bool written = stream_.good();
  const int write_error = errno;  // of the failed write, if one failed
  stream_.close();
  if (!written || stream_.fail()) {
    throw std::runtime_error("cannot write '" + target_.string() +
                             "': write failed: " + std::strerror(written ? errno : write_error));
  }
  // Onto the disk before the rename, so that the target is the old file or the complete new one
  // even after a power loss (a killed process needs only the rename).
  const int descriptor = ::open(temporary_.c_str(), O_RDONLY | O_CLOEXEC);
  if (descriptor < 0 || ::fsync(descriptor) != 0) {
    const int error = errno;
    if (descriptor >= 0) ::close(descriptor);
    throw std::runtime_error("cannot write '" + target_.string() +
                             "': cannot sync it: " + std::strerror(error));
  }
  ::close(descriptor);
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) throw std::runtime_error("cannot write '" + target_.string() + "': " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  AtomicOutputFile file(path.string());
  file.stream() << text;
  file.commit();
}

}  // namespace nsr::experiments
