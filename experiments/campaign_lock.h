#pragma once
// The lock of a campaign's runs folder, <runs>/campaign.lock: one `nsr campaign run` at a time
// per folder, so that no two trainings write one run. It is an flock(2) on the file, which holds
// the pid of the campaign that took it. The runs the campaign starts inherit the lock, so it is
// free only once the campaign and every run it started have ended (a campaign killed with
// SIGKILL passes SIGINT on to its runs, which checkpoint and stop: experiments/cli/sweep_command).
// The kernel drops the lock of a process that dies, so a killed campaign leaves no stale lock.

#include <filesystem>
#include <optional>
#include <string>

namespace nsr::experiments {

// The lock file of the runs folder `runs_folder`.
std::filesystem::path campaign_lock_file(const std::filesystem::path& runs_folder);

// The lock, held for the object's lifetime.
class CampaignLock {
 public:
  // Creates `runs_folder` if needed and takes its lock, writing this process's pid into it.
  // Throws std::runtime_error naming the file and the holder's pid when another process holds
  // it, or when it cannot be created.
  explicit CampaignLock(const std::filesystem::path& runs_folder);
  ~CampaignLock();
  CampaignLock(const CampaignLock&) = delete;
  CampaignLock& operator=(const CampaignLock&) = delete;

 private:
  int descriptor_ = -1;  // the open lock file (inherited by the runs)
};

// The pid written in the lock of `runs_folder` when some process holds it, else nullopt (no
// lock file, or nobody holds it).
std::optional<std::string> campaign_lock_holder(const std::filesystem::path& runs_folder);

}  // namespace nsr::experiments
