#pragma once
// `nsr fk`: forward kinematics of the Fetch arm. Sets the seven arm joints and prints the world
// pose of gripper_link and the world position of the grip point.

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// ---------------------------------------------------------------------------------------------
// Arguments
// ---------------------------------------------------------------------------------------------

// The option values of `nsr fk` as typed on the command line; checked by run_fk_command.
struct FkArguments {
  std::string joints;                    // --joints J1,...,J7 (rad, kFetchArmJointNames order)
  std::string torso = "0";               // --torso T (m, torso lift position)
  std::string urdf;                      // --urdf FILE (empty: the project's robots/fetch.urdf)
  std::string base = "0.6919,0.7441,0";  // --base X,Y,Z (m, world position of base_link)
};

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

// Adds the `fk` subcommand to `app`, binding its options to `args` (which must outlive `app`).
CLI::App* add_fk_command(CLI::App& app, FkArguments& args);

// Runs `nsr fk` and prints two lines to `out`:
//   gripper_link X Y Z QW QX QY QZ   (pose of gripper_link in world, QW >= 0)
//   grip X Y Z                       (world position of the grip point)
// Throws UsageError on malformed values and std::runtime_error (or the library's exceptions)
// when the robot cannot be loaded. Returns the exit code (0).
int run_fk_command(const FkArguments& args, std::ostream& out);

}  // namespace nsr::cli
