// `nsr fk`: forward kinematics of the Fetch arm (see fk_command.h).

#include "experiments/cli/fk_command.h"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <vector>

#include "experiments/cli/arguments.h"
#include "sim/fetch_robot.h"
#include "sim/physics_world.h"

namespace nsr::cli {
namespace {

// ---------------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------------

// Decimals of every printed number.
constexpr int kDecimals = 6;

// `value` with values that would print as -0.000000 turned into 0.
double without_negative_zero(double value) { return std::abs(value) < 0.5e-6 ? 0.0 : value; }

// Writes " v0 v1 ..." with kDecimals fixed decimals.
template <typename Vector>
void write_numbers(std::ostream& out, const Vector& values) {
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    out << ' ' << without_negative_zero(values[i]);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

CLI::App* add_fk_command(CLI::App& app, FkArguments& args) {
  CLI::App* fk = app.add_subcommand(
      "fk", "Forward kinematics: set the seven arm joints, print the gripper pose");
  fk->add_option("--joints", args.joints,
                 "The seven arm joint positions in rad, comma-separated, in the order "
                 "shoulder_pan, shoulder_lift, upperarm_roll, elbow_flex, forearm_roll, "
                 "wrist_flex, wrist_roll")
      ->required()
      ->type_name("J1,...,J7");
  fk->add_option("--torso", args.torso, "Torso lift position in m")
      ->type_name("T")
      ->capture_default_str();
  fk->add_option("--urdf", args.urdf,
                 "Robot description (default: the project's robots/fetch.urdf)")
      ->type_name("FILE");
  fk->add_option("--base", args.base, "World position of base_link in m")
      ->type_name("X,Y,Z")
      ->capture_default_str();
  return fk;
}

int run_fk_command(const FkArguments& args, std::ostream& out) {
  // Check every value before loading anything.
  const std::vector<double> joints = parse_number_list("--joints", args.joints, 7);
  const double torso_m = parse_number("--torso", args.torso);
  const std::vector<double> base = parse_number_list("--base", args.base, 3);

  sim::FetchRobotOptions options;
  options.urdf_path = resolve_urdf_path(args.urdf);
  options.p_WBase = Eigen::Vector3d(base[0], base[1], base[2]);
  options.torso_position_m = torso_m;

  sim::PhysicsWorld world;
  sim::FetchRobot robot(world, options);
  std::array<double, 7> q{};
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = joints[i];
  robot.set_arm_joint_positions(q);

  const Eigen::Isometry3d X_WGripper = robot.X_WGripper();
  Eigen::Quaterniond quat(X_WGripper.rotation());
  quat.normalize();
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  const Eigen::Vector3d p_WGrip = robot.p_WGrip();

  const auto old_flags = out.flags();
  const auto old_precision = out.precision();
  out << std::fixed << std::setprecision(kDecimals);
  out << "gripper_link";
  write_numbers(out, X_WGripper.translation());
  write_numbers(out, Eigen::Vector4d(quat.w(), quat.x(), quat.y(), quat.z()));
  out << "\ngrip";
  write_numbers(out, p_WGrip);
  out << '\n';
  out.flags(old_flags);
  out.precision(old_precision);
  return 0;
}

}  // namespace nsr::cli
