// The commands that need rendering, in a build without it (see no_rendering_command.h).

#include "experiments/cli/no_rendering_command.h"

#include <CLI/CLI.hpp>
#include <string>

#include "experiments/rendering.h"

namespace nsr::cli {

CLI::App* add_no_rendering_command(CLI::App& app, const char* name, const char* summary) {
  CLI::App* command = app.add_subcommand(
      name, std::string(summary) + " (not in this build: configured with -DNSR_WITH_RENDER=OFF)");
  // Every argument after the name is left unparsed (--help first still prints the help).
  command->prefix_command();
  return command;
}

void run_no_rendering_command() { throw experiments::NoRenderingError(); }

}  // namespace nsr::cli
