// MuJoCo's soft joint limits on the Fetch arm, held to MuJoCo 2.2.2's own excursion past a limit
// (a MuJoCo 2.2.2 trace of the reach_random_301 actions of tests/data/mujoco_traces on the
// Gymnasium-Robotics Reach scene).

#include "sim/soft_joint_limit_constraint.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "sim/fetch_env.h"

namespace nsr::sim {
namespace {

const std::string kTraceDir = std::string(NSR_TEST_DATA_DIR) + "/mujoco_traces/";

std::vector<Eigen::Vector4d> read_actions(const std::string& path) {
  std::ifstream file(path);
  std::vector<Eigen::Vector4d> actions;
  for (std::string line; std::getline(file, line);) {
    std::istringstream in(line);
    Eigen::Vector4d a;
    if (in >> a[0] >> a[1] >> a[2] >> a[3]) actions.push_back(a);
  }
  return actions;
}

TEST(SoftJointLimits, ShoulderLiftPassesItsLimitAsFarAsMujocos) {
  // MuJoCo's shoulder_lift goes to -1.234, -1.252 and -1.263 rad after steps 15, 16 and 20,
  // past its -1.221 limit under the weld's pull; a hard limit held it at -1.221.
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  ResetOverrides overrides;
  overrides.goal = Eigen::Vector3d(1.3, 0.8, 0.5);
  env->reset(std::uint64_t{0}, overrides);
  const int joint = env->robot().model().joint_index("shoulder_lift_joint");
  const std::vector<Eigen::Vector4d> actions = read_actions(kTraceDir + "reach_random_301.actions");
  ASSERT_EQ(actions.size(), 50u);
  double lowest = 0.0;
  int lowest_step = 0;
  for (std::size_t t = 0; t < actions.size(); ++t) {
    env->step(actions[t]);
    const double q = env->robot().model().joint_position(joint);
    if (q < lowest) {
      lowest = q;
      lowest_step = static_cast<int>(t) + 1;
    }
  }
  std::cout << "shoulder_lift lowest " << lowest << " after step " << lowest_step
            << " (MuJoCo -1.263 after step 20; limit -1.221)\n";
  EXPECT_NEAR(lowest, -1.263, 0.008);
  EXPECT_LT(lowest, -1.221 - 0.02);  // clearly past the limit, as MuJoCo's
}

TEST(SoftJointLimits, AJointPastItsLimitReturnsWithoutOvershoot) {
  // Placed 0.05 rad past its limit at rest, with the weld holding the gripper where it then is,
  // the joint is pushed back towards the limit (here 0.0275 rad within 0.1 s, to where the soft
  // row balances the weld) and never beyond it.
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  FetchRobot& robot = env->robot();
  std::array<double, 7> q = robot.arm_joint_positions();
  const int joint = robot.model().joint_index("shoulder_lift_joint");
  const double lower = robot.model().joints()[joint].lower;
  q[1] = lower - 0.05;
  robot.set_arm_joint_positions(q);
  double highest = -10.0;
  for (int substep = 0; substep < 50; ++substep) {
    env->world().step(1);
    highest = std::max(highest, robot.model().joint_position(joint));
  }
  const double after = robot.model().joint_position(joint);
  std::cout << "from " << lower - 0.05 << " to " << after << " in 0.1 s (limit " << lower << ")\n";
  EXPECT_GT(after, lower - 0.035);
  EXPECT_LT(highest, lower);  // the limit row only pushes the joint out of the violation
}

}  // namespace
}  // namespace nsr::sim
