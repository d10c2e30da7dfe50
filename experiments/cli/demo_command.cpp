// `nsr demo`: the current main job (see demo_command.h).

#include "experiments/cli/demo_command.h"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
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
// Scene and path
// ---------------------------------------------------------------------------------------------

// The benchmark table: centre and half-extents (m); its top is at z = 0.4.
const Eigen::Vector3d kTableCentre_W{1.3, 0.75, 0.2};
const Eigen::Vector3d kTableHalfExtents{0.25, 0.35, 0.2};
// The benchmark's gripper_extra_height for setup (m).
constexpr double kGripperExtraHeight_m = 0.2;
// Largest accepted --steps-per-leg.
constexpr int kMaxStepsPerLeg = 1000;

// One straight piece of the demo path: a constant action held for a number of env steps.
struct Leg {
  const char* name;        // printed in the leg column
  Eigen::Vector4d action;  // (dx, dy, dz, fingers), each in [-1, 1]
  int steps;               // env steps
};

// The demo path with `n` steps per horizontal and upward leg.
std::vector<Leg> demo_path(int n) {
  return {
      {"+x", Eigen::Vector4d(1, 0, 0, 0), n},
      {"+y", Eigen::Vector4d(0, 1, 0, 0), n},
      {"-x", Eigen::Vector4d(-1, 0, 0, 0), n},
      {"-y", Eigen::Vector4d(0, -1, 0, 0), n},
      {"-z", Eigen::Vector4d(0, 0, -1, 0), kDemoDownSteps},
      {"+z", Eigen::Vector4d(0, 0, 1, 0), n},
      {"open", Eigen::Vector4d(0, 0, 0, 1), kDemoFingerSteps},
      {"close", Eigen::Vector4d(0, 0, 0, -1), kDemoFingerSteps},
  };
}

// ---------------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------------

// Column widths of the per-step table.
constexpr int kStepWidth = 4;
constexpr int kLegWidth = 5;
constexpr int kNumberWidth = 8;

// `value` with values that would print as -0.0000 turned into 0.
double without_negative_zero(double value) { return std::abs(value) < 0.5e-4 ? 0.0 : value; }

// Writes the header line of the per-step table.
void write_header(std::ostream& out) {
  out << std::setw(kStepWidth) << "step"
      << "  " << std::left << std::setw(kLegWidth) << "leg" << std::right << ' '
      << std::setw(kNumberWidth) << "grip_x" << ' ' << std::setw(kNumberWidth) << "grip_y" << ' '
      << std::setw(kNumberWidth) << "grip_z"
      << "  " << std::setw(kNumberWidth) << "finger_r" << ' ' << std::setw(kNumberWidth)
      << "finger_l" << '\n';
}

// Writes one line of the per-step table.
void write_step(std::ostream& out, int step, const char* leg, const Eigen::Vector3d& p_WGrip,
                const Eigen::Vector2d& fingers) {
  out << std::setw(kStepWidth) << step << "  " << std::left << std::setw(kLegWidth) << leg
      << std::right;
  for (int i = 0; i < 3; ++i) {
    out << ' ' << std::setw(kNumberWidth) << without_negative_zero(p_WGrip[i]);
  }
  out << ' ';
  for (int i = 0; i < 2; ++i) {
    out << ' ' << std::setw(kNumberWidth) << without_negative_zero(fingers[i]);
  }
  out << '\n';
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

CLI::App* add_demo_command(CLI::App& app, DemoArguments& args) {
  CLI::App* demo = app.add_subcommand(
      "demo",
      "Drive the gripper along a fixed path over the table, print grip and fingers per step");
  demo->add_option("--steps-per-leg", args.steps_per_leg,
                   "Env steps (0.04 s, 5 cm each) of each +x, +y, -x, -y and +z leg")
      ->type_name("N")
      ->capture_default_str();
  demo->add_option("--urdf", args.urdf,
                   "Robot description (default: the project's robots/fetch.urdf)")
      ->type_name("FILE");
  return demo;
}

int run_demo_command(const DemoArguments& args, std::ostream& out) {
  // Check every value before building anything.
  const int steps_per_leg =
      parse_integer("--steps-per-leg", args.steps_per_leg, 1, kMaxStepsPerLeg);

  sim::FetchRobotOptions options;
  options.urdf_path = resolve_urdf_path(args.urdf);
  options.block_gripper = false;

  sim::PhysicsWorld world;
  world.add_ground_plane(0.0);
  world.add_static_box(kTableCentre_W, kTableHalfExtents);
  sim::FetchRobot robot(world, options);
  robot.setup(kGripperExtraHeight_m);

  const auto old_flags = out.flags();
  const auto old_precision = out.precision();
  out << std::fixed << std::setprecision(4);
  write_header(out);
  int step = 0;
  for (const Leg& leg : demo_path(steps_per_leg)) {
    for (int i = 0; i < leg.steps; ++i) {
      robot.step(leg.action);
      write_step(out, ++step, leg.name, robot.p_WGrip(), robot.finger_positions());
    }
  }
  const Eigen::Vector3d p_WGrip = robot.p_WGrip();
  out << "final grip " << without_negative_zero(p_WGrip.x()) << ' '
      << without_negative_zero(p_WGrip.y()) << ' ' << without_negative_zero(p_WGrip.z())
      << " after " << step << " env steps, " << world.time_s() << " s simulated\n";
  out.flags(old_flags);
  out.precision(old_precision);
  return 0;
}

}  // namespace nsr::cli
