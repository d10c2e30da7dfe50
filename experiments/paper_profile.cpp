// The paper's figures and profiles on disk (see paper_profile.h).

#include "experiments/paper_profile.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <stdexcept>
#include <system_error>

#include "sim/data_directory.h"

namespace nsr::experiments {

namespace fs = std::filesystem;

fs::path paper_folder() { return sim::data_directory() / "experiments" / "paper"; }

std::vector<std::string> paper_names(bool profiles) {
  const fs::path folder = profiles ? paper_folder() / "profiles" : paper_folder();
  std::vector<std::string> names;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    if (!profiles && entry.is_directory() && entry.path().filename() != "profiles")
      names.push_back(entry.path().filename().string());
    if (profiles && entry.path().extension() == ".yaml")
      names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

fs::path paper_profile_file(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos) return {};
  const fs::path file = paper_folder() / "profiles" / (name + ".yaml");
  std::error_code error;
  return fs::is_regular_file(file, error) ? file : fs::path();
}

PaperProfile read_paper_profile(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw std::runtime_error(file.string() + ": expected a map of keys");
  PaperProfile profile;
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    const std::string where = file.string() + ":" + std::to_string(entry.first.Mark().line + 1);
    if (!entry.second.IsScalar())
      throw std::runtime_error(where + ": key '" + key + "': expected a single value");
    if (key == "seeds") {
      int seeds = 0;
      try {
        seeds = entry.second.as<int>();
      } catch (const YAML::Exception&) {
        throw std::runtime_error(where + ": key 'seeds': expected an integer");
      }
      if (seeds < 1) throw std::runtime_error(where + ": key 'seeds': must be at least 1");
      profile.seeds = seeds;
    } else {
      profile.overrides.push_back(key + "=" + entry.second.Scalar());
    }
  }
  return profile;
}

std::vector<fs::path> configs_in(const fs::path& folder) {
  std::vector<fs::path> configs;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml")
      configs.push_back(entry.path());
  std::sort(configs.begin(), configs.end());
  return configs;
}

}  // namespace nsr::experiments
