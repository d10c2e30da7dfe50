#pragma once
// `nsr snapshot`: renders the first frame of an episode of a Fetch task (after reset with a
// seed) off screen and writes it as a PNG.

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// The option values of `nsr snapshot` as typed on the command line; checked by
// run_snapshot_command.
struct SnapshotArguments {
  std::string env;                 // --env ID (FetchReach, FetchPickAndPlace, ...)
  std::string seed = "0";          // --seed S (the reset seed)
  std::string camera = "default";  // --camera default|front|side|top
  std::string size = "640x480";    // --size WxH (pixels)
  std::string out;                 // --out FILE.png
};

// The command's one-line description in `nsr --help` (also that of its refusal in a build
// without rendering, cli/no_rendering_command.h).
inline constexpr const char* kSnapshotSummary =
    "Render the first frame of an episode of a task to a PNG";

// Adds the `snapshot` subcommand to `app`, binding its options to `args` (which must outlive
// `app`).
CLI::App* add_snapshot_command(CLI::App& app, SnapshotArguments& args);

// Runs `nsr snapshot`: checks every value, makes the env, resets it with the seed, renders its
// scene snapshot and writes the PNG (through a temporary file), then prints
// "wrote FILE (WxH)" to `out`. Throws UsageError on malformed values (unknown env or camera,
// bad size or seed, empty --out) and std::runtime_error on failure. Returns 0.
int run_snapshot_command(const SnapshotArguments& args, std::ostream& out);

}  // namespace nsr::cli
