#pragma once
// Helpers of the kill -9 and full-disk tests (kill_resume_test, full_disk_test): starting `nsr`
// as a child process under a file-size limit or without root's permission override, waiting
// for it, and comparing run files without their wall-clock fields.
//
// Wall-clock fields, the only bytes in which a resumed run's files may differ from an
// uninterrupted run's:
//   progress.csv     the columns time_total_s, time_env_s and time_update_s (the last three);
//   checkpoint.ckpt  the trainer's time_total_s, time_env_s and time_update_s (three doubles
//                    after the record's worker count and four counters) and, as it covers
//                    them, the checksum (the last 8 bytes).

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "tests/experiments/child_process.h"

namespace nsr::test_support {

// ---------------------------------------------------------------------------------------------
// Child processes with faults
// ---------------------------------------------------------------------------------------------

// How a child process is handicapped.
struct ChildFaults {
  // RLIMIT_FSIZE in bytes (none: unlimited). SIGXFSZ is ignored, so a write past the limit
  // fails with EFBIG, as on a full disk, instead of killing the process.
  std::optional<std::uint64_t> file_size_limit;
  // Drops CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH from the child's bounding set, so that a
  // root user (the test machine's) is refused a read-only folder like anybody else.
  bool respect_permissions = false;
};

// A file-size limit of `bytes`, and only that.
inline ChildFaults file_size_limit(std::uint64_t bytes) {
  ChildFaults faults;
  faults.file_size_limit = bytes;
  return faults;
}

// Permissions respected (read-only folders refused), and only that.
inline ChildFaults permissions_respected() {
  ChildFaults faults;
  faults.respect_permissions = true;
  return faults;
}

// Whether a child started with respect_permissions = true would be refused a read-only folder:
// not root, or root allowed to drop the capabilities (CAP_SETPCAP). Asked of a throwaway child.
inline bool permissions_can_be_enforced() {
  if (::geteuid() != 0) return true;
  const pid_t pid = ::fork();
  if (pid == 0) {
    const bool dropped = ::prctl(PR_CAPBSET_DROP, 1 /* CAP_DAC_OVERRIDE */, 0, 0, 0) == 0 &&
                         ::prctl(PR_CAPBSET_DROP, 2 /* CAP_DAC_READ_SEARCH */, 0, 0, 0) == 0;
    ::_exit(dropped ? 0 : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// Starts `program words...` like start_process (own process group, stdout and stderr to
// `output`) with `faults` applied in the child before exec. Returns its pid, or -1.
inline pid_t start_faulty_process(const std::string& program, std::vector<std::string> words,
                                  const std::filesystem::path& output, const ChildFaults& faults) {
  words.insert(words.begin(), program);
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int out = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out >= 0) {
      ::dup2(out, STDOUT_FILENO);
      ::dup2(out, STDERR_FILENO);
    }
    if (faults.respect_permissions && ::geteuid() == 0) {
      // After exec root gets the bounding set only: no override of file permissions.
      if (::prctl(PR_CAPBSET_DROP, 1 /* CAP_DAC_OVERRIDE */, 0, 0, 0) != 0 ||
          ::prctl(PR_CAPBSET_DROP, 2 /* CAP_DAC_READ_SEARCH */, 0, 0, 0) != 0)
        ::_exit(126);
    }
    if (faults.file_size_limit) {
      ::signal(SIGXFSZ, SIG_IGN);  // ignored dispositions survive exec
      const rlimit limit{rlim_t(*faults.file_size_limit), rlim_t(*faults.file_size_limit)};
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
    }
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  if (pid > 0) ::setpgid(pid, pid);
  return pid;
}

// What a finished child did.
struct ChildExit {
  int exit_code = -1;  // its exit status (-1 when it was killed)
  int signal = 0;      // the signal that killed it (0: it exited)
  std::string output;  // its stdout and stderr
};

// Waits for `pid` and reads its output file.
inline ChildExit wait_child(pid_t pid, const std::filesystem::path& output) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  ChildExit result;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  result.output = read_text(output);
  return result;
}

// Runs `program words...` to its end with `faults` (output in `output`).
inline ChildExit run_child(const std::string& program, const std::vector<std::string>& words,
                           const std::filesystem::path& output, const ChildFaults& faults = {}) {
  const pid_t pid = start_faulty_process(program, words, output, faults);
  if (pid < 0) return {};
  return wait_child(pid, output);
}

// ---------------------------------------------------------------------------------------------
// Run files without their wall-clock fields
// ---------------------------------------------------------------------------------------------

// progress.csv text with the last three columns (the wall-clock times) of every line removed.
// A partial last line (a torn row) is kept whole, so that it still shows as a difference.
inline std::string progress_without_wall_clock(const std::string& text) {
  std::string result;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) {
      result += text.substr(begin);  // partial: no newline
      break;
    }
    std::string line = text.substr(begin, end - begin);
    for (int column = 0; column < 3; ++column) {
      const std::size_t comma = line.rfind(',');
      if (comma == std::string::npos) break;
      line.resize(comma);
    }
    result += line + '\n';
    begin = end + 1;
  }
  return result;
}

// The bytes of a checkpoint file with its wall-clock fields and its checksum zeroed (see the
// top of this file; rl/checkpoint.h has the layout). A file too short for that is returned as
// it is.
inline std::string checkpoint_without_wall_clock(std::string bytes) {
  auto little_endian = [&](std::size_t at) {
    std::uint64_t value = 0;
    for (int i = 0; i < 8; ++i) value |= std::uint64_t(std::uint8_t(bytes[at + i])) << (8 * i);
    return value;
  };
  const std::size_t fingerprint_size_at = 8 + 4;  // after the magic and the version
  if (bytes.size() < fingerprint_size_at + 8) return bytes;
  const std::uint64_t fingerprint_size = little_endian(fingerprint_size_at);
  const std::size_t payload_at = fingerprint_size_at + 8 + fingerprint_size + 8;
  // Trainer::save: int32 workers, int64 cycles, env steps, episodes, updates, then the times.
  const std::size_t times_at = payload_at + 4 + 4 * 8;
  if (bytes.size() < times_at + 3 * 8 + 8) return bytes;
  std::fill(bytes.begin() + std::ptrdiff_t(times_at), bytes.begin() + std::ptrdiff_t(times_at + 24),
            '\0');
  std::fill(bytes.end() - 8, bytes.end(), '\0');
  return bytes;
}

// The checkpoint at `path` without its wall-clock fields ("" when missing).
inline std::string checkpoint_state(const std::filesystem::path& path) {
  return checkpoint_without_wall_clock(read_text(path));
}

// The progress.csv at `path` without its wall-clock columns ("" when missing).
inline std::string progress_state(const std::filesystem::path& path) {
  return progress_without_wall_clock(read_text(path));
}

// The lines of `text` (without their line breaks).
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace nsr::test_support
