#include "experiments/run_folder.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "experiments/build_info.h"
#include "io/atomic_file_writer.h"

namespace nsr::experiments {

namespace {

// The standard output of a shell command (empty when it fails), and whether it succeeded.
bool run_and_capture(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return false;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), n);
  return pclose(pipe) == 0;
}

// `text` in single quotes for a POSIX shell.
std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

// The local time now as ISO 8601.
std::string now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S%z", &local);
  return text;
}

// `text` without surrounding blanks.
std::string trimmed(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

}  // namespace

std::string cpu_model_from_cpuinfo(const std::string& cpuinfo) {
  // The keys in order of preference: x86's, then those of ARM and other kernels.
  for (const std::string wanted : {"model name", "Model", "Hardware", "cpu model"}) {
    std::istringstream lines(cpuinfo);
    std::string line;
    while (std::getline(lines, line)) {
      const std::size_t colon = line.find(':');
      if (colon == std::string::npos || trimmed(line.substr(0, colon)) != wanted) continue;
      const std::string value = trimmed(line.substr(colon + 1));
      if (!value.empty()) return value;
    }
  }
  return "unknown";
}

std::string read_cpu_model() {
  std::ifstream file("/proc/cpuinfo");
  if (!file) return "unknown";
  std::ostringstream text;
  text << file.rdbuf();
  return cpu_model_from_cpuinfo(text.str());
}

std::string yaml_quoted(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) quoted += c;
  }
  return quoted + "\"";
}

GitState read_git_state(const std::filesystem::path& repository) {
  GitState state;
  const std::string git = "git -C " + shell_quoted(repository.string());
  std::string output;
  if (!run_and_capture(git + " rev-parse HEAD 2>/dev/null", output)) return state;
  while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
  state.commit = output;
  state.known = true;
  if (run_and_capture(git + " status --porcelain --untracked-files=no 2>/dev/null", output))
    state.dirty = !output.empty();
  return state;
}

GitState build_git_state() {
  GitState state;
  state.commit = kBuildCommit;
  state.dirty = kBuildDirty;
  state.known = state.commit != "unknown";
  return state;
}

std::filesystem::path RunFolder::path_for(const ExperimentConfig& config) {
  return std::filesystem::path(config.runs_dir) / config.name /
         ("seed" + std::to_string(config.seed));
}

std::filesystem::path RunFolder::checkpoint_file(int rank) const {
  return path_ / (rank == 0 ? std::string("checkpoint.ckpt")
                            : "checkpoint.rank" + std::to_string(rank) + ".ckpt");
}

void RunFolder::create(const ExperimentConfig& config, const GitState& build,
                       const GitState& source_tree, int processes,
                       const std::string& simulator) const {
  if (std::filesystem::exists(config_file()))
    throw std::runtime_error(path_.string() + " already holds a run; continue it with `nsr train " +
                             "--resume " + path_.string() + "` or choose another name or seed");
  std::error_code error;
  std::filesystem::create_directories(path_, error);
  if (error)
    throw std::runtime_error(path_.string() + ": cannot create the run folder: " + error.message());
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const long long episodes_per_epoch =
      1LL * config.cycles_per_epoch * config.rollouts_per_worker * config.workers * processes;
  std::ostringstream metadata;
  metadata << "# nsr-bullet run metadata\n"
           << "git_commit: " << build.commit << "  # the commit nsr was built from\n"
           << "git_dirty: " << (build.known ? (build.dirty ? "true" : "false") : "unknown") << "\n";
  // The source tree, where it is not what the program was built from.
  if (source_tree.known &&
      (!build.known || source_tree.commit != build.commit || source_tree.dirty != build.dirty))
    metadata << "source_commit: " << source_tree.commit
             << "  # the source tree's at the start: not this build's\n"
             << "source_dirty: " << (source_tree.dirty ? "true" : "false") << "\n";
  metadata << "simulator: " << yaml_quoted(simulator) << "\n"
           << "started: " << now_iso8601() << "\n"
           << "host: " << host << "\n"
           << "cpu: " << yaml_quoted(read_cpu_model()) << "\n"
           << "cpu_count: " << std::thread::hardware_concurrency() << "\n"
           << "processes: " << processes << "\n"
           << "workers_per_process: " << config.workers << "\n"
           << "episodes_per_epoch: " << episodes_per_epoch
           << "  # cycles x rollouts per worker x workers x processes\n";
  io::write_file_atomically(metadata_file(), metadata.str());
  io::write_file_atomically(config_file(), to_yaml(config));
}

std::string RunFolder::recorded_simulator() const {
  if (!std::filesystem::exists(metadata_file())) return "";
  try {
    const YAML::Node simulator = YAML::LoadFile(metadata_file().string())["simulator"];
    return simulator && simulator.IsScalar() ? simulator.as<std::string>() : "";
  } catch (const YAML::Exception&) {
    return "";  // unreadable metadata: no fingerprint known
  }
}

ExperimentConfig RunFolder::load_config() const {
  if (!std::filesystem::exists(config_file()))
    throw ConfigError(path_.string() + ": not a run folder (no config.yaml)");
  return load_experiment_config(config_file().string());
}

void RunFolder::mark_finished(const std::string& summary) const {
  io::write_file_atomically(finished_marker(), summary + "\n");
}

}  // namespace nsr::experiments
