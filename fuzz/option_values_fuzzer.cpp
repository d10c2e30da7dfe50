// Fuzz harness of the parsers of option values on the nsr command line: the camera lists of
// `--camera` and `video_camera` (experiments/video_cameras), `--size WxH`, the number lists of
// `--joints`, `--base`, `--goal` and `--object-xy`, integers and numbers
// (experiments/cli/arguments), the `--seeds` and `--set` lists of `nsr sweep`
// (experiments/sweep) and the `key=value` config overrides (experiments/experiment_config).
// The first input byte picks the parser (and its count or range), the rest is the value; each
// parser's results are checked against what it promises.

#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/cli/arguments.h"
#include "experiments/experiment_config.h"
#include "experiments/sweep.h"
#include "experiments/video_cameras.h"
#include "fuzz/fuzz_support.h"

namespace {

// ---------------------------------------------------------------------------------------------
// The parsers
// ---------------------------------------------------------------------------------------------

// Which parser an input's first byte picks (byte mod kParserCount).
enum Parser : int {
  kCameraList = 0,  // parse_camera_list, cameras_named, camera_video_paths
  kVideoSize,       // parse_image_size as `nsr render --size` (2..4096, even)
  kSnapshotSize,    // parse_image_size as `nsr snapshot --size` (1..8192)
  kNumberList,      // parse_number_list of 7, 3 or 2 numbers (byte / kParserCount mod 3)
  kInteger,         // parse_integer in [1, 10000]
  kNumber,          // parse_number
  kSeedSpec,        // parse_seed_spec
  kSweepSetting,    // parse_sweep_setting
  kConfigOverride,  // apply_override on the default config
  kParserCount
};

// Runs the parser `parser` on `text` and checks its result; lets the errors it throws by design
// through.
void parse(int parser, int variant, const std::string& text) {
  switch (parser) {
    case kCameraList: {
      const std::vector<std::string> names = nsr::experiments::parse_camera_list(text);
      if (names.empty()) nsr::fuzz::finding("parse_camera_list accepted no camera");
      if (std::set<std::string>(names.begin(), names.end()).size() != names.size())
        nsr::fuzz::finding("parse_camera_list accepted a camera twice");
      if (nsr::experiments::cameras_named(names).size() != names.size())
        nsr::fuzz::finding("cameras_named lost a camera");
      const std::vector<std::string> paths =
          nsr::experiments::camera_video_paths("out/video.mp4", names);
      if (std::set<std::string>(paths.begin(), paths.end()).size() != names.size())
        nsr::fuzz::finding("two cameras share a video file");
      return;
    }
    case kVideoSize:
    case kSnapshotSize: {
      const bool video = parser == kVideoSize;
      const int low = video ? 2 : 1;
      const int high = video ? 4096 : 8192;
      const auto [width, height] = nsr::cli::parse_image_size("--size", text, low, high, video);
      if (width < low || width > high || height < low || height > high)
        nsr::fuzz::finding("parse_image_size accepted a size out of range");
      if (video && (width % 2 != 0 || height % 2 != 0))
        nsr::fuzz::finding("parse_image_size accepted an odd video size");
      return;
    }
    case kNumberList: {
      const std::size_t count = std::size_t(variant % 3 == 0 ? 7 : variant % 3 == 1 ? 3 : 2);
      const std::vector<double> values = nsr::cli::parse_number_list("--joints", text, count);
      if (values.size() != count) nsr::fuzz::finding("parse_number_list gave another count");
      for (const double value : values)
        if (!std::isfinite(value)) nsr::fuzz::finding("parse_number_list accepted a non-finite");
      return;
    }
    case kInteger: {
      const int value = nsr::cli::parse_integer("--episodes", text, 1, 10000);
      if (value < 1 || value > 10000) nsr::fuzz::finding("parse_integer accepted out of range");
      return;
    }
    case kNumber: {
      if (!std::isfinite(nsr::cli::parse_number("--torso", text)))
        nsr::fuzz::finding("parse_number accepted a non-finite number");
      return;
    }
    case kSeedSpec: {
      const std::vector<std::uint64_t> seeds = nsr::experiments::parse_seed_spec(text);
      if (seeds.empty()) nsr::fuzz::finding("parse_seed_spec accepted no seed");
      if (seeds.size() > 10000) nsr::fuzz::finding("parse_seed_spec accepted too many seeds");
      if (std::set<std::uint64_t>(seeds.begin(), seeds.end()).size() != seeds.size())
        nsr::fuzz::finding("parse_seed_spec accepted a seed twice");
      return;
    }
    case kSweepSetting: {
      const nsr::experiments::SweepSetting setting = nsr::experiments::parse_sweep_setting(text);
      if (setting.key.empty() || setting.values.empty())
        nsr::fuzz::finding("parse_sweep_setting accepted no key or no value");
      if (std::set<std::string>(setting.values.begin(), setting.values.end()).size() !=
          setting.values.size())
        nsr::fuzz::finding("parse_sweep_setting accepted a value twice");
      return;
    }
    case kConfigOverride: {
      nsr::experiments::ExperimentConfig config;
      nsr::experiments::apply_override(config, text);
      return;
    }
    default:
      return;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int parser = data[0] % kParserCount;
  const int variant = data[0] / kParserCount;
  const std::string text(nsr::fuzz::as_text(data + 1, size - 1));
  try {
    parse(parser, variant, text);
  } catch (const nsr::cli::UsageError& error) {  // arguments.h
    nsr::fuzz::expect_one_line_error(error);
  } catch (const nsr::experiments::SweepError& error) {  // sweep.h
    nsr::fuzz::expect_one_line_error(error);
  } catch (const nsr::experiments::ConfigError& error) {  // experiment_config.h
    nsr::fuzz::expect_one_line_error(error);
  } catch (const std::invalid_argument& error) {  // video_cameras.h
    if (parser != kCameraList) throw;
    nsr::fuzz::expect_one_line_error(error);
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Seeds: the option values of the README's and the commands' examples
// ---------------------------------------------------------------------------------------------

std::vector<nsr::fuzz::GeneratedSeed> nsr::fuzz::generated_seeds() {
  const std::vector<std::pair<int, std::string>> examples = {
      {kCameraList, "default"},
      {kCameraList, "default,top"},
      {kCameraList, " front , side,top"},
      {kVideoSize, "640x480"},
      {kSnapshotSize, "1920X1080"},
      {kNumberList, "0,0,0,0,0,0,0"},
      {kNumberList + kParserCount, "0.2869,0.2641,0"},
      {kNumberList + 2 * kParserCount, "1.25,0.6"},
      {kInteger, "200"},
      {kNumber, " -0.05 "},
      {kNumber, "1e-3"},
      {kSeedSpec, "0-4"},
      {kSeedSpec, "0,2,7"},
      {kSweepSetting, "method=none,nsr"},
      {kSweepSetting, "updates_per_cycle=40,80, 120"},
      {kConfigOverride, "critic_lr=1e8"},
      {kConfigOverride, "reset_rejection=null"},
      {kConfigOverride, "video_camera=\"default, top\""},
      {kConfigOverride, "label='NSR (2x)'"},
  };
  std::vector<GeneratedSeed> seeds;
  for (std::size_t i = 0; i < examples.size(); ++i)
    seeds.push_back({"example" + std::to_string(i),
                     with_first_byte(char(examples[i].first), examples[i].second)});
  return seeds;
}
