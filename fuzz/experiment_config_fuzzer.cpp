// Fuzz harness of the YAML experiment configs (experiments/experiment_config): feeds
// load_experiment_config a chain of up to three files linked by `base:` and a list of
// command-line overrides, all cut from one input, and checks that every loaded config writes
// back (to_yaml) into a file that loads as the same config.
//
// Input: FILE0 [SEPARATOR FILE1 [SEPARATOR FILE2 [SEPARATOR OVERRIDES]]], where SEPARATOR is
// kPartSeparator. FILE0 is <scratch>/configs/run/config.yaml (the file loaded), FILE1
// <scratch>/configs/base.yaml (what `base: ../base.yaml` names, as the paper's configs do) and
// FILE2 <scratch>/configs/base2.yaml (`base: base2.yaml` from FILE1); OVERRIDES holds one
// "key=value" per line. A part that is absent is no file.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "experiments/experiment_config.h"
#include "fuzz/fuzz_support.h"

namespace {

// ---------------------------------------------------------------------------------------------
// The input's layout
// ---------------------------------------------------------------------------------------------

// Between the parts of an input.
constexpr std::string_view kPartSeparator = "\n#@@ next part @@\n";

// Where the three files go, below the scratch folder.
const std::filesystem::path& top_file() {
  static const std::filesystem::path path =
      nsr::fuzz::scratch_folder() / "configs" / "run" / "config.yaml";
  return path;
}
const std::filesystem::path& base_file() {
  static const std::filesystem::path path = nsr::fuzz::scratch_folder() / "configs" / "base.yaml";
  return path;
}
const std::filesystem::path& second_base_file() {
  static const std::filesystem::path path = nsr::fuzz::scratch_folder() / "configs" / "base2.yaml";
  return path;
}

// The lines of `text` (without their line breaks), empty lines skipped.
std::vector<std::string> lines_of(std::string_view text) {
  std::vector<std::string> lines;
  for (const std::string_view line : nsr::fuzz::split_input(text, "\n", text.size() + 1))
    if (!line.empty()) lines.emplace_back(line);
  return lines;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::string_view> parts =
      nsr::fuzz::split_input(nsr::fuzz::as_text(data, size), kPartSeparator, 4);
  const std::filesystem::path* const files[] = {&top_file(), &base_file(), &second_base_file()};
  for (std::size_t i = 0; i < 3; ++i) {
    std::error_code error;
    std::filesystem::remove(*files[i], error);
    if (i < parts.size()) nsr::fuzz::write_file(*files[i], parts[i]);
  }
  const std::vector<std::string> overrides =
      parts.size() > 3 ? lines_of(parts[3]) : std::vector<std::string>{};

  nsr::experiments::ExperimentConfig config;
  try {
    config = nsr::experiments::load_experiment_config(top_file().string(), overrides);
  } catch (const nsr::experiments::ConfigError& error) {
    nsr::fuzz::expect_one_line_error(error);
    return 0;
  }

  // A loaded config is valid and writes back into a config that loads as the same.
  const std::filesystem::path written = nsr::fuzz::scratch_folder() / "written" / "config.yaml";
  nsr::fuzz::write_file(written, nsr::experiments::to_yaml(config));
  nsr::experiments::ExperimentConfig reloaded;
  try {
    reloaded = nsr::experiments::load_experiment_config(written.string());
  } catch (const nsr::experiments::ConfigError& error) {
    nsr::fuzz::finding(std::string("to_yaml of a loaded config does not load: ") + error.what());
  }
  reloaded.source_file = config.source_file;
  if (!(reloaded == config)) nsr::fuzz::finding("to_yaml of a loaded config loads differently");
  try {
    (void)nsr::experiments::to_trainer_settings(config);
  } catch (const nsr::experiments::ConfigError& error) {
    nsr::fuzz::finding(std::string("a loaded config has no trainer settings: ") + error.what());
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Seeds: the project's configs, alone and with their bases
// ---------------------------------------------------------------------------------------------

std::vector<nsr::fuzz::GeneratedSeed> nsr::fuzz::generated_seeds() {
  const std::string separator(kPartSeparator);
  const std::string base = project_file("experiments/paper/base.yaml");
  std::vector<GeneratedSeed> seeds;
  const std::vector<std::string> configs = {"experiments/quickstart.yaml",
                                            "experiments/paper/base.yaml",
                                            "experiments/paper/fig3/push_nsr.yaml",
                                            "experiments/paper/fig3/reach_ddpg_her.yaml",
                                            "experiments/paper/fig4/push_repeat3.yaml",
                                            "experiments/paper/fig5/reach_random.yaml",
                                            "experiments/paper/reuse/pick_and_place_5x.yaml"};
  int index = 0;
  for (const std::string& config : configs) {
    const std::string text = project_file(config);
    const std::string number = std::to_string(index++);
    // The file alone (a `base:` then names a missing file), and with the paper's base.
    seeds.push_back({"config" + number, text});
    seeds.push_back({"config" + number + "_with_base", text + separator + base});
  }
  // A chain of three files: a config, the paper's base, and a base of that base; then overrides.
  const std::string top = project_file("experiments/paper/fig3/pick_and_place_nsr.yaml");
  const std::string middle = "base: base2.yaml\n" + base;
  const std::string bottom = "epochs: 3\nworkers: 2\nvideo_camera: default,top\n";
  seeds.push_back({"chain_of_three", join_parts({top, middle, bottom}, separator)});
  seeds.push_back({"chain_with_overrides",
                   join_parts({top, middle, bottom,
                               "seed=3\nworkers=2\ncritic_lr=0.0003\nreset_rejection=null\n"
                               "video_camera='front, side'\nlabel=\"NSR (2x)\"\n"},
                              separator)});
  // A cycle of bases.
  seeds.push_back(
      {"cycle_of_bases",
       join_parts({"base: ../base.yaml\n", "base: base2.yaml\n", "base: base.yaml\n"}, separator)});
  return seeds;
}
