#include "experiments/sweep.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>

#include "experiments/rendering.h"

namespace nsr::experiments {

namespace {

// ---------------------------------------------------------------------------------------------
// Text helpers
// ---------------------------------------------------------------------------------------------

// The most seeds a sweep takes (a guard against "1-1000000000").
constexpr std::size_t kMaxSeeds = 10000;

// `text` without leading and trailing blanks.
std::string trimmed(std::string_view text) {
  const std::size_t first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const std::size_t last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

// `text` split at every `separator` (an empty text gives one empty piece).
std::vector<std::string> split(std::string_view text, char separator) {
  std::vector<std::string> pieces;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    pieces.push_back(trimmed(text.substr(start, end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return pieces;
}

// A whole text of decimal digits as an unsigned integer, or false.
bool parse_unsigned(std::string_view text, std::uint64_t& value) {
  if (text.empty() || text.front() < '0' || text.front() > '9') return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

// The key of an override "key=value" (trimmed; the whole text without '=').
std::string override_key(const std::string& text) {
  return trimmed(std::string_view(text).substr(0, text.find('=')));
}

// `value` as a YAML scalar for an override: plain when it holds only folder-safe characters,
// otherwise single-quoted.
std::string yaml_scalar(const std::string& value) {
  if (!value.empty() && folder_safe(value) == value) return value;
  std::string quoted = "'";
  for (const char c : value) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

// The "key: value" lines of to_yaml(config) as key -> value (the header comment skipped).
std::vector<std::pair<std::string, std::string>> yaml_entries(const ExperimentConfig& config) {
  std::vector<std::pair<std::string, std::string>> entries;
  std::istringstream lines(to_yaml(config));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.front() == '#') continue;
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    entries.emplace_back(line.substr(0, colon), line.substr(colon + 2));
  }
  return entries;
}

// The environment variable `name` as an int, or `fallback` when it is not set. Throws
// SweepError when it is set but not a number.
int environment_int(const char* name, int fallback) {
  const char* text = std::getenv(name);
  if (!text) return fallback;
  std::uint64_t value = 0;
  if (!parse_unsigned(trimmed(text), value) || value > 1000000)
    throw SweepError(std::string("environment variable ") + name +
                     ": expected a process count or rank, got '" + text + "'");
  return int(value);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Parsing the options
// ---------------------------------------------------------------------------------------------

std::vector<std::uint64_t> parse_seed_spec(const std::string& spec) {
  const std::string expected =
      "--seeds: expected seeds such as 1-5, 0,2,7 or 3, got '" + spec + "'";
  std::vector<std::uint64_t> seeds;
  std::set<std::uint64_t> seen;
  for (const std::string& item : split(spec, ',')) {
    std::uint64_t first = 0;
    std::uint64_t last = 0;
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) {
      if (!parse_unsigned(item, first)) throw SweepError(expected);
      last = first;
    } else if (!parse_unsigned(trimmed(std::string_view(item).substr(0, dash)), first) ||
               !parse_unsigned(trimmed(std::string_view(item).substr(dash + 1)), last)) {
      throw SweepError(expected);
    }
    if (last < first)
      throw SweepError("--seeds: the range '" + item + "' is reversed (write " +
                       std::to_string(last) + "-" + std::to_string(first) + ")");
    if (last - first >= kMaxSeeds)
      throw SweepError("--seeds: more than " + std::to_string(kMaxSeeds) + " seeds in '" + spec +
                       "'");
    for (std::uint64_t seed = first;; ++seed) {
      if (!seen.insert(seed).second)
        throw SweepError("--seeds: seed " + std::to_string(seed) + " is given twice in '" + spec +
                         "'");
      seeds.push_back(seed);
      if (seeds.size() > kMaxSeeds)
        throw SweepError("--seeds: more than " + std::to_string(kMaxSeeds) + " seeds in '" + spec +
                         "'");
      if (seed == last) break;
    }
  }
  return seeds;
}

SweepSetting parse_sweep_setting(const std::string& text) {
  const std::string where = "--set " + text + ": ";
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos)
    throw SweepError(where + "expected KEY=VALUE1,VALUE2,... (e.g. --set method=none,nsr)");
  SweepSetting setting;
  setting.key = trimmed(std::string_view(text).substr(0, equals));
  if (setting.key.empty()) throw SweepError(where + "no key before '='");
  if (setting.key == "seed") throw SweepError(where + "the seeds are set by --seeds");
  if (setting.key == "name")
    throw SweepError(where + "the sweep names its runs itself (set the name once as an override)");
  setting.values = split(std::string_view(text).substr(equals + 1), ',');
  for (std::size_t i = 0; i < setting.values.size(); ++i) {
    if (setting.values[i].empty()) throw SweepError(where + "an empty value");
    for (std::size_t j = 0; j < i; ++j)
      if (setting.values[j] == setting.values[i])
        throw SweepError(where + "the value '" + setting.values[i] + "' is given twice");
  }
  return setting;
}

std::string folder_safe(const std::string& value) {
  std::string safe = value;
  for (char& c : safe) {
    const bool kept = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '+' || c == '-';
    if (!kept) c = '_';
  }
  return safe;
}

// ---------------------------------------------------------------------------------------------
// Planning
// ---------------------------------------------------------------------------------------------

std::vector<SweepPoint> plan_sweep(const std::string& config_path,
                                   const std::vector<std::uint64_t>& seeds,
                                   const std::vector<SweepSetting>& settings,
                                   const std::vector<std::string>& common_overrides) {
  if (seeds.empty()) throw SweepError("--seeds: no seeds");

  // The common overrides: the seed is the sweep's; the file and the overrides must load.
  std::set<std::string> common_keys;
  for (const std::string& text : common_overrides) {
    const std::string key = override_key(text);
    if (key == "seed") throw SweepError("override '" + text + "': the seeds are set by --seeds");
    common_keys.insert(key);
  }
  const ExperimentConfig base = load_experiment_config(config_path, common_overrides);
  check_config_renderable(base);  // before any run starts

  // Every setting on its own: a known key, values the key takes.
  std::set<std::string> setting_keys;
  for (const SweepSetting& setting : settings) {
    std::string text = setting.key + "=";
    for (std::size_t i = 0; i < setting.values.size(); ++i)
      text += (i ? "," : "") + setting.values[i];
    if (setting.values.empty()) throw SweepError("--set " + text + ": no values");
    if (!setting_keys.insert(setting.key).second)
      throw SweepError("--set " + text + ": the key '" + setting.key + "' has two --set options");
    if (common_keys.count(setting.key))
      throw SweepError("--set " + text + ": the key '" + setting.key +
                       "' is also set by an override");
    for (const std::string& value : setting.values) {
      std::vector<std::string> overrides = common_overrides;
      overrides.push_back(setting.key + "=" + value);
      try {
        load_experiment_config(config_path, overrides);
      } catch (const ConfigError& error) {
        throw SweepError("--set " + text + ": " + error.what());
      }
    }
  }

  // The points: the combinations (odometer, the last setting fastest), then the seeds.
  std::vector<SweepPoint> points;
  std::map<std::filesystem::path, std::size_t> point_of_folder;
  std::vector<std::size_t> choice(settings.size(), 0);
  while (true) {
    for (const std::uint64_t seed : seeds) {
      SweepPoint point;
      point.index = points.size();
      point.overrides = common_overrides;
      point.overrides.push_back("seed=" + std::to_string(seed));
      std::string suffix;
      for (std::size_t s = 0; s < settings.size(); ++s) {
        const std::string& value = settings[s].values[choice[s]];
        point.overrides.push_back(settings[s].key + "=" + value);
        suffix += '_';
        suffix += folder_safe(settings[s].key);
        suffix += '-';
        suffix += folder_safe(value);
      }
      if (!settings.empty()) {
        point.overrides.push_back("name=" + yaml_scalar(base.name + suffix));
        // Each grid point is its own curve in plots: the config's label (or, when --set varies
        // more than the method, the method) followed by the settings; a label-less config swept
        // over methods alone keeps the method names.
        bool only_method = true, sets_label = false;
        std::string settings_text;
        for (std::size_t s = 0; s < settings.size(); ++s) {
          only_method = only_method && settings[s].key == "method";
          sets_label = sets_label || settings[s].key == "label";
          settings_text += " " + settings[s].key + "=" + settings[s].values[choice[s]];
        }
        if (!sets_label && !(base.label.empty() && only_method)) {
          const std::string curve = base.label.empty() ? base.method : base.label;
          point.overrides.push_back("label=" + yaml_scalar(curve + settings_text));
        }
      }
      try {
        point.config = load_experiment_config(config_path, point.overrides);
        check_config_renderable(point.config);
      } catch (const ConfigError& error) {
        std::string what = "grid point";
        for (std::size_t i = common_overrides.size(); i < point.overrides.size(); ++i)
          what += " " + point.overrides[i];
        throw SweepError(what + ": " + error.what());
      }
      point.folder = RunFolder::path_for(point.config);
      const auto [found, inserted] =
          point_of_folder.emplace(point.folder.lexically_normal(), point.index);
      if (!inserted)
        throw SweepError("grid points " + std::to_string(found->second + 1) + " and " +
                         std::to_string(point.index + 1) + " would share the run folder " +
                         point.folder.string() + " (values that differ only in characters " +
                         "a folder name cannot hold?)");
      points.push_back(std::move(point));
    }
    // The next combination.
    std::size_t s = settings.size();
    while (s > 0 && ++choice[s - 1] == settings[s - 1].values.size()) choice[--s] = 0;
    if (s == 0) break;
  }
  return points;
}

// ---------------------------------------------------------------------------------------------
// The state of a point
// ---------------------------------------------------------------------------------------------

RunState run_state(const RunFolder& folder, const std::string& simulator) {
  if (folder.finished()) return RunState::kFinished;
  if (folder.has_checkpoint())
    return folder.made_with_another_simulator(simulator) ? RunState::kStale : RunState::kResume;
  if (std::filesystem::exists(folder.config_file())) return RunState::kRestart;
  return RunState::kNew;
}

void clear_run_folder(const RunFolder& folder, const std::vector<std::string>& keep) {
  std::error_code error;
  if (!std::filesystem::exists(folder.path(), error)) return;
  std::vector<std::filesystem::path> doomed;
  for (const auto& entry : std::filesystem::directory_iterator(folder.path(), error)) {
    const std::string name = entry.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) doomed.push_back(entry.path());
  }
  if (error)
    throw std::runtime_error(folder.path().string() +
                             ": cannot list the run folder: " + error.message());
  for (const std::filesystem::path& path : doomed) {
    std::filesystem::remove_all(path, error);
    if (error) throw std::runtime_error(path.string() + ": cannot remove: " + error.message());
  }
}

std::vector<std::string> differing_keys(const ExperimentConfig& a, const ExperimentConfig& b) {
  const auto entries_a = yaml_entries(a);
  const auto entries_b = yaml_entries(b);
  std::vector<std::string> keys;
  for (std::size_t i = 0; i < std::min(entries_a.size(), entries_b.size()); ++i)
    if (entries_a[i] != entries_b[i]) keys.push_back(entries_a[i].first);
  return keys;
}

std::filesystem::path stale_folder_path(const RunFolder& folder) {
  const std::string base = folder.path().string() + ".stale-" + folder.recorded_simulator();
  std::filesystem::path path = base;
  for (int n = 2; std::filesystem::exists(path); ++n) path = base + "-" + std::to_string(n);
  return path;
}

std::vector<std::string> train_command_line(const std::string& config_path, const SweepPoint& point,
                                            RunState state) {
  switch (state) {
    case RunState::kResume:
      return {"train", "--resume", point.folder.string()};
    case RunState::kNew:
    case RunState::kRestart:
    case RunState::kStale: {
      std::vector<std::string> arguments{"train", config_path};
      arguments.insert(arguments.end(), point.overrides.begin(), point.overrides.end());
      return arguments;
    }
    case RunState::kFinished:
      break;
  }
  throw std::invalid_argument(point.folder.string() + ": a finished run has no command line");
}

// ---------------------------------------------------------------------------------------------
// Sharing the grid between MPI processes
// ---------------------------------------------------------------------------------------------

ProcessShare process_share_from_environment() {
  ProcessShare share;
  const bool open_mpi = std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr;
  const char* size_name = open_mpi ? "OMPI_COMM_WORLD_SIZE" : "PMI_SIZE";
  const char* rank_name = open_mpi ? "OMPI_COMM_WORLD_RANK" : "PMI_RANK";
  share.size = environment_int(size_name, 1);
  if (share.size <= 1) return ProcessShare{};
  share.rank = environment_int(rank_name, -1);
  if (share.rank < 0 || share.rank >= share.size)
    throw SweepError(std::string("environment variable ") + rank_name + ": expected a rank below " +
                     std::to_string(share.size) + " (" + size_name + ")");
  return share;
}

}  // namespace nsr::experiments
