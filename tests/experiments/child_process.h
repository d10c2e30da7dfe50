#pragma once
// Helpers of the tests that run `nsr` as a child process and watch the files it writes (the
// sweep and campaign tests): reading files, listing a folder, polling, starting the process.

#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace nsr::test_support {

// The whole text of a file ("" when it is missing).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// Every file below `root`, as paths relative to it, sorted.
inline std::set<std::string> files_below(const std::filesystem::path& root) {
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root))
    if (entry.is_regular_file()) files.insert(entry.path().lexically_relative(root).string());
  return files;
}

// Polls `condition` every 10 ms until it holds or `timeout_s` passes; returns whether it held.
// Under a sanitizer (NSR_TEST_TIME_SCALE 10, tests/CMakeLists.txt) the program runs several times
// slower, and so the wait is that many times longer.
inline bool wait_for(const std::function<bool()>& condition, double timeout_s) {
  using Clock = std::chrono::steady_clock;
  const double scaled_timeout_s = timeout_s * NSR_TEST_TIME_SCALE;
  const Clock::time_point deadline =
      Clock::now() +
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(scaled_timeout_s));
  while (Clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

// Starts `program words...` as a child process in its own process group (as `setsid` would),
// its stdout and stderr going to `output`. Returns its pid (also its process group), or -1.
inline pid_t start_process(const std::string& program, std::vector<std::string> words,
                           const std::filesystem::path& output) {
  words.insert(words.begin(), program);
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const int out = open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out >= 0) {
      dup2(out, STDOUT_FILENO);
      dup2(out, STDERR_FILENO);
    }
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  if (pid > 0) setpgid(pid, pid);
  return pid;
}

}  // namespace nsr::test_support
