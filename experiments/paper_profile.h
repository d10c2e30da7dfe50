#pragma once
// The paper's figures and profiles on disk (experiments/paper/): each figure is a folder of run
// configs (fig3/, fig4/, ...), each profile a file profiles/<name>.yaml of `seeds: N` plus run
// keys that scale the reference protocol down (smoke, quick) or keep it (paper). `nsr
// reproduce` and `nsr campaign` read them here.

#include <filesystem>
#include <string>
#include <vector>

namespace nsr::experiments {

// A profile: its seed count and its run keys as overrides ("key=value").
struct PaperProfile {
  int seeds = 1;                       // `seeds: N`, at least 1
  std::vector<std::string> overrides;  // every other key, in file order
};

// experiments/paper/ of the data folder (sim/data_directory.h: the source tree, or share/nsr-bullet
// of an install).
std::filesystem::path paper_folder();

// The names of the figure folders (every folder but profiles/) or, with `profiles`, of the
// profile files (without .yaml) in experiments/paper/, sorted.
std::vector<std::string> paper_names(bool profiles);

// experiments/paper/profiles/<name>.yaml, or an empty path when there is no such profile.
std::filesystem::path paper_profile_file(const std::string& name);

// Reads a profile file: `seeds: N` and run keys as overrides (which the config loader checks
// later, naming the override). Throws std::runtime_error "FILE:LINE: ..." when it is not a map
// of single values or `seeds` is not a positive integer.
PaperProfile read_paper_profile(const std::filesystem::path& file);

// The run configs (*.yaml) of a folder, sorted by path.
std::vector<std::filesystem::path> configs_in(const std::filesystem::path& folder);

}  // namespace nsr::experiments
