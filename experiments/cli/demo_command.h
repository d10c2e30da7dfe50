#pragma once
// `nsr demo`: the current main job. Builds the benchmark scene (floor, table, Fetch), runs the
// benchmark's setup, then drives the gripper through a fixed path of full actions and prints
// the grip position and finger positions after every env step.

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// ---------------------------------------------------------------------------------------------
// Arguments
// ---------------------------------------------------------------------------------------------

// The option values of `nsr demo` as typed on the command line; checked by run_demo_command.
struct DemoArguments {
  std::string steps_per_leg = "8";  // --steps-per-leg N (env steps of each horizontal leg)
  std::string urdf;                 // --urdf FILE (empty: the project's robots/fetch.urdf)
};

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

// Env steps of the leg down onto the table.
inline constexpr int kDemoDownSteps = 12;
// Env steps of each of the finger legs (open, then close).
inline constexpr int kDemoFingerSteps = 3;

// Adds the `demo` subcommand to `app`, binding its options to `args` (which must outlive `app`).
CLI::App* add_demo_command(CLI::App& app, DemoArguments& args);

// Runs `nsr demo`: N steps each of +x, +y, -x, -y, 12 steps of -z, N steps of +z, 3 steps
// opening and 3 closing the fingers. Prints a header line, one line per env step
// (step, leg, grip x y z, finger r l) and a summary line. Throws UsageError on malformed values
// and the library's exceptions on failure. Returns the exit code (0).
int run_demo_command(const DemoArguments& args, std::ostream& out);

}  // namespace nsr::cli
