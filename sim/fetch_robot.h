#pragma once
// The Fetch arm of the Gymnasium-Robotics benchmark, loaded from the project's own URDF into a
// PhysicsWorld, with the benchmark's end-effector control (the mocap weld) and finger servos.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "sim/robot_model.h"

namespace nsr::sim {

class PhysicsWorld;
class SoftWeldConstraint;
class JointSpringDamperConstraint;
class JointDampingForces;
class SoftJointLimitConstraint;
class MujocoJointInertia;

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

// Everything that differs between the uses of the robot (tasks, the fk command, tests).
struct FetchRobotOptions {
  // The URDF to load; defaults to the project's robots/fetch.urdf.
  std::string urdf_path = default_fetch_urdf_path();
  // World position of the base_link origin (Push and PickAndPlace: (0.6919, 0.7441, 0)).
  Eigen::Vector3d p_WBase{0.6919, 0.7441, 0.0};
  // The torso lift is locked at this position (the benchmark's v1 semantics hold it at 0); with
  // exact_mujoco_joints it starts there and moves as the MJCF's joint does.
  double torso_position_m = 0.0;
  // Blocked gripper (Reach, Push, Slide): a[3] is ignored; the fingers are put back at 0 after
  // every step, as the benchmark's step callback does (the approximation welds them shut).
  bool block_gripper = false;

  // Also model contacts between the arm's own links (MuJoCo does). Arm links still collide with
  // the robot's body (base, torso, head), the table and objects either way. Over 10000 random
  // env steps arm links never touch each other (tests/sim/fetch_robot_test.cpp checks it), yet
  // testing their ~15 close pairs costs 40 % of a step, so by default they are not tested.
  bool arm_self_collision = false;

  // MuJoCo's arm dynamics and weld exactly (docs/physics.md): the arm's and the blocked fingers'
  // armature on the diagonal of the joint-space inertia and their joint damping implicit
  // (sim/mujoco_joint_inertia), the blocked fingers' soft limits, the
  // MJCF's torso joint (below its limit at the start, rising) and base slides (damping 1e11, on
  // the floor), the weld's rows as MuJoCo 2.2.2's (SoftWeldOptions), the soft limits with
  // MuJoCo's dof_invweight0 and the mocap's orientation as mocap_set_action leaves it. false: the
  // faster approximation (the armature as link inertia, the rotation-vector weld to q_down, the
  // torso locked and the base fixed, blocked fingers welded shut). The actuated fingers
  // (PickAndPlace) are the approximation's either way.
  bool exact_mujoco_joints = true;

  // Path of the project's robots/fetch.urdf (from the build's data folder).
  static std::string default_fetch_urdf_path();
};

// The seven arm joints in the order the fk command and the tests use.
inline constexpr std::array<const char*, 7> kFetchArmJointNames = {
    "shoulder_pan_joint", "shoulder_lift_joint", "upperarm_roll_joint", "elbow_flex_joint",
    "forearm_roll_joint", "wrist_flex_joint",    "wrist_roll_joint"};

// The links moved by the arm joints, shoulder to fingertips.
inline constexpr std::array<const char*, 10> kFetchArmLinkNames = {
    "shoulder_pan_link",     "shoulder_lift_link",   "upperarm_roll_link", "elbow_flex_link",
    "forearm_roll_link",     "wrist_flex_link",      "wrist_roll_link",    "gripper_link",
    "r_gripper_finger_link", "l_gripper_finger_link"};

// ---------------------------------------------------------------------------------------------
// FetchRobot
// ---------------------------------------------------------------------------------------------

// The robot in a world: load, setup, one env step of end-effector control, and state queries.
class FetchRobot {
 public:
  // Env-step constants of the benchmark.
  static constexpr int kSubstepsPerEnvStep = 20;         // 20 x 0.002 s = 0.04 s
  static constexpr double kActionScale_m = 0.05;         // a[0:3] * 0.05 m per step
  static constexpr double kFingerControlMax_m = 0.2;     // finger ctrlrange [0, 0.2]
  static constexpr double kFingerStiffness_N_m = 30000;  // position actuator kp

  // Loads the URDF into `world` (which must outlive the robot). Throws std::runtime_error with
  // the file and element on bad input.
  FetchRobot(PhysicsWorld& world, const FetchRobotOptions& options = {});
  ~FetchRobot();
  FetchRobot(const FetchRobot&) = delete;
  FetchRobot& operator=(const FetchRobot&) = delete;

  // ------------------------------------------------------------------ kinematic state access
  // Sets the seven arm joints (kFetchArmJointNames order), zero velocities, and updates the
  // kinematics; used by the fk command and to reset.
  void set_arm_joint_positions(const std::array<double, 7>& q);
  // The seven arm joint positions in kFetchArmJointNames order.
  std::array<double, 7> arm_joint_positions() const;
  // Pose of gripper_link in world.
  Eigen::Isometry3d X_WGripper() const;
  // World position of the `grip` frame (gripper_link + 0.02 m along its x): the benchmark's
  // end-effector point.
  Eigen::Vector3d p_WGrip() const;
  // World linear velocity of the grip point (m/s).
  Eigen::Vector3d v_WGrip() const;
  // Finger joint positions (r, l) in metres; positive opens (0 when blocked).
  Eigen::Vector2d finger_positions() const;
  // Finger joint velocities (r, l) in m/s (0 when blocked).
  Eigen::Vector2d finger_velocities() const;

  // Restores a joint state (as saved with model().joint_state()) as a reset does: the weld and
  // the finger servos hold the restored pose, and no impulse of earlier substeps carries over.
  void restore(const JointState& state);

  // ------------------------------------------------------------------ control
  // The benchmark's setup: the weld target is set to grip + (-0.498, 0.005, -0.431 + h) with the
  // gripper pointing down, and 200 physics substeps pull the arm straight there. Push and Slide
  // set their target 6 cm into the table: the fingers land on it and slide on towards the target
  // under MuJoCo's soft contacts, ending where MuJoCo's do (docs/physics.md).
  //
  // With `p_WTarget_xy` (world xy, m), the target's xy is replaced by it; its z and orientation
  // stay the benchmark's. FetchEnv's gripper_xy reset override runs this from the pre-setup
  // state.
  //
  // Returns the benchmark's initial_gripper_xpos: the grip point at the start of the last
  // substep, where the benchmark reads it (site_xpos after mj_step is computed before the step
  // integrates). The robot itself is left at the end of the last substep.
  Eigen::Vector3d setup(double gripper_extra_height_m,
                        const std::optional<Eigen::Vector2d>& p_WTarget_xy = {});
  // Sets the controls for one env step from a 4-D action (clipped to [-1, 1]): the weld target
  // is re-anchored at the gripper's current pose plus 0.05 m * a[0:3], with the fixed downward
  // orientation; each finger's servo target is clip(q + a[3], 0, 0.2) (unless blocked).
  //
  // `X_WGripper_anchor`: the gripper pose the mocap re-anchors at, if not the current one
  // (PickAndPlace's stale kinematics, FetchEnv).
  void set_action(const Eigen::Vector4d& action,
                  const Eigen::Isometry3d* X_WGripper_anchor = nullptr);
  // set_action + 20 world substeps.
  void step(const Eigen::Vector4d& action, const Eigen::Isometry3d* X_WGripper_anchor = nullptr);

  // The multibody model (links, joints, frames) behind the robot.
  const RobotModel& model() const { return *model_; }
  RobotModel& model() { return *model_; }
  const FetchRobotOptions& options() const { return options_; }
  // Whether MuJoCo's free motion replaces Bullet's articulated-body pass for the robot
  // (PhysicsWorld::add_free_motion): the exact model, every collider with MuJoCo's contacts.
  bool steps_free_motion() const { return free_motion_; }

  // The fixed gripper orientation held by the weld: +90 deg about world y, (w,x,y,z) =
  // (0.7071, 0, 0.7071, 0): gripper x points to world -z.
  static Eigen::Quaterniond gripper_down_orientation();

 private:
  PhysicsWorld& world_;
  FetchRobotOptions options_;
  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<SoftWeldConstraint> weld_;
  std::unique_ptr<JointDampingForces> arm_damping_;
  std::unique_ptr<MujocoJointInertia> joint_inertia_;     // exact_mujoco_joints only
  std::unique_ptr<SoftJointLimitConstraint> arm_limits_;  // MuJoCo's soft limits of the arm
  // The exact fingers' soft limits.
  std::unique_ptr<SoftJointLimitConstraint> finger_limits_;
  // Whether the blocked fingers are the MJCF's slide joints (the exact model), reset to 0 after
  // every step.
  bool exact_fingers() const { return options_.exact_mujoco_joints && options_.block_gripper; }
  // joint_inertia_ steps the free motion (PhysicsWorld::add_free_motion).
  bool free_motion_ = false;
  std::unique_ptr<JointSpringDamperConstraint> finger_drive_;
  std::array<int, 7> arm_joint_indices_{};           // indices into model_->joints()
  std::array<int, 2> finger_joint_indices_{-1, -1};  // (r, l); -1 when welded
  int gripper_frame_ = -1;                           // frame index of gripper_link
  int grip_frame_ = -1;                              // frame index of grip
};

}  // namespace nsr::sim
