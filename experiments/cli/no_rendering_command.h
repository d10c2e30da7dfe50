#pragma once
// The commands that need rendering (`nsr snapshot`, `nsr render`) in a build without it
// (configured with -DNSR_WITH_RENDER=OFF, experiments/rendering.h): still listed by `nsr --help`,
// so that users learn they exist, and each refusing in one line, whatever its arguments, with
// exit status 1: "nsr snapshot: error: this build has no rendering (configured with
// -DNSR_WITH_RENDER=OFF); reconfigure with -DNSR_WITH_RENDER=ON to make images and videos".
// Compiled only into such a build, where it stands in for cli/snapshot_command and
// cli/render_command.

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// Adds the subcommand `name` to `app`, described as `summary` followed by "(not in this build:
// configured with -DNSR_WITH_RENDER=OFF)", taking any arguments (none is checked: the command
// cannot run whatever they are). `nsr <name> --help` prints that description.
CLI::App* add_no_rendering_command(CLI::App& app, const char* name, const char* summary);

// Runs a command added by add_no_rendering_command: throws experiments::NoRenderingError (which
// the command line reports as "nsr <name>: error: <kNoRenderingReason>", exit status 1).
[[noreturn]] void run_no_rendering_command();

}  // namespace nsr::cli
