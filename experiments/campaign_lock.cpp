// The lock of a campaign's runs folder (see campaign_lock.h).

#include "experiments/campaign_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace nsr::experiments {

namespace {

namespace fs = std::filesystem;

// The text of the open file `descriptor` from its start, blanks and line breaks trimmed.
std::string pid_text(int descriptor) {
  char buffer[64] = {};
  const ssize_t n = ::pread(descriptor, buffer, sizeof buffer - 1, 0);
  std::string text(buffer, n > 0 ? std::size_t(n) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text.empty() ? "unknown" : text;
}

}  // namespace

fs::path campaign_lock_file(const fs::path& runs_folder) { return runs_folder / "campaign.lock"; }

CampaignLock::CampaignLock(const fs::path& runs_folder) {
  std::error_code error;
  fs::create_directories(runs_folder, error);
  if (error)
    throw std::runtime_error(runs_folder.string() +
                             ": cannot create the runs folder: " + error.message());
  const fs::path file = campaign_lock_file(runs_folder);
  // Not close-on-exec: the runs inherit the lock (see the file comment).
  descriptor_ = ::open(file.c_str(), O_RDWR | O_CREAT, 0644);
  if (descriptor_ < 0)
    throw std::runtime_error(file.string() + ": cannot open: " + std::strerror(errno));
  if (::flock(descriptor_, LOCK_EX | LOCK_NB) != 0) {
    const int reason = errno;
    const std::string holder = pid_text(descriptor_);
    ::close(descriptor_);
    descriptor_ = -1;
    if (reason == EWOULDBLOCK)
      throw std::runtime_error(
          file.string() + " is held by the campaign with pid " + holder +
          " (or by its runs, still stopping): one campaign at a time per runs folder; stop it "
          "with kill -INT " +
          holder +
          " and start again once `nsr campaign status` says it is "
          "not running");
    throw std::runtime_error(file.string() + ": cannot lock: " + std::strerror(reason));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(descriptor_, 0) != 0 ||
      ::pwrite(descriptor_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
    const int reason = errno;
    ::close(descriptor_);
    descriptor_ = -1;
    throw std::runtime_error(file.string() + ": cannot write: " + std::strerror(reason));
  }
}

CampaignLock::~CampaignLock() {
  if (descriptor_ >= 0) ::close(descriptor_);
}

std::optional<std::string> campaign_lock_holder(const fs::path& runs_folder) {
  const int descriptor = ::open(campaign_lock_file(runs_folder).c_str(), O_RDONLY | O_CLOEXEC);
  if (descriptor < 0) return std::nullopt;
  std::optional<std::string> holder;
  if (::flock(descriptor, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    holder = pid_text(descriptor);
  } else {
    ::flock(descriptor, LOCK_UN);
  }
  ::close(descriptor);
  return holder;
}

}  // namespace nsr::experiments
