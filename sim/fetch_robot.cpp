#include "sim/fetch_robot.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "sim/data_directory.h"
#include "sim/joint_damping_forces.h"
#include "sim/joint_spring_damper_constraint.h"
#include "sim/mesh_library.h"
#include "sim/mujoco_contact_solver.h"
#include "sim/mujoco_joint_inertia.h"
#include "sim/physics_world.h"
#include "sim/soft_joint_limit_constraint.h"
#include "sim/soft_weld_constraint.h"
#include "sim/urdf_loader.h"

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// The benchmark's robot settings (Gymnasium-Robotics robot.xml / shared.xml; see docs/physics.md)
// ---------------------------------------------------------------------------------------------

// MuJoCo's joint armature on the arm (kg m^2), emulated as rotor inertia.
constexpr double kArmArmature = 1.0;
constexpr double kForearmRollArmature = 2.7538;
// MuJoCo 2.2.2's body_invweight0 (translation) of robot0:gripper_link in the benchmark's scene,
// read from MuJoCo (m->body_invweight0 of the Gymnasium-Robotics scene, through a small
// MuJoCo harness outside this repository): at the body's centre of mass, with the base's slide
// joints, which this model does not have (here 0.0426 at the centre of mass without them). The
// weld's regulariser of all six rows (exact joints only).
constexpr double kBenchmarkGripperInverseWeight = 0.04588;
// forearm_roll has a spring of 10 N m/rad towards 0.
constexpr double kForearmRollStiffness = 10.0;
// The weld's solref (0.02, 1) and solimp (0.9, 0.95, 0.001).
constexpr SoftConstraintParameters kWeldParameters{0.02, 1.0, 0.9, 0.95, 0.001, 0.5, 2.0};
// Sliding friction 1 everywhere on the robot; the fingers add torsional friction 0.05 m.
constexpr double kRobotFriction = 1.0;
constexpr double kFingerTorsionalFriction = 0.05;
// The MJCF's torso lift joint (exact joints only): range [0.0386, 0.3861] m, damping 1e7 N s/m,
// armature 1 kg. The benchmark starts it at qpos0 = 0, 3.86 cm below its lower limit, and the
// soft limit lifts it against the damping through every episode (MuJoCo 2.2.2: 1.4 mm after
// the setup, 7.4 mm after 50 more env steps).
constexpr JointOverride kBenchmarkTorsoJoint{0.0386, 0.3861, 1e7};
constexpr double kTorsoArmature = 1.0;
// The MJCF's base: three slide joints (slide0..2) with damping 1e11 N s/m and no armature. The
// damping is implicit, so the base barely moves, but MuJoCo's solver finds the constraint forces
// with the base free (as far as its floor contacts let it): the weld then pulls the arm as
// MuJoCo's.
constexpr double kBenchmarkBaseSlideDamping = 1e11;
// MuJoCo 2.2.2's dof_invweight0 of the benchmark's limited joints (m->dof_invweight0 of the
// Gymnasium-Robotics scene, measured through a small MuJoCo harness outside this repository):
// the soft limits' regulariser (exact joints only). They differ from this model's own where
// MuJoCo's finger armature of 100 holds the fingers (shoulder_pan 0.0737 against 0.150 here,
// shoulder_lift 0.340 against 0.278).
const std::map<std::string, double> kBenchmarkDofInverseWeights = {
    {"shoulder_pan_joint", 0.073664},
    {"shoulder_lift_joint", 0.340356},
    {"elbow_flex_joint", 0.682978},
    {"wrist_flex_joint", 0.809460},
    {"torso_lift_joint", 0.055460}};
constexpr std::array<const char*, 3> kBaseSlideJointNames = {"base_slide_x", "base_slide_y",
                                                             "base_slide_z"};
// MuJoCo's invweight0 of the benchmark's fingers (1/kg, measured with MuJoCo 2.2.2 on the
// Gymnasium-Robotics Fetch scene): their slide joints carry an armature of 100, which the
// simulation's fingers do not (docs/physics.md), so the value computed from Bullet's mass matrix
// (0.14) would make their contacts 2.5 times as soft as MuJoCo's.
constexpr double kBenchmarkRightFingerInverseWeight = 0.0567499102;
constexpr double kBenchmarkLeftFingerInverseWeight = 0.056724568;
// The MJCF's joint origins, where Gymnasium-Robotics' robot.xml rounds the fetch_ros URDF's to
// 0.1 mm (4 decimals; the fingers' are left: their pads are placed as the MJCF's either way).
// The grip point moves by them 0.1 mm in x: with the URDF's, every episode's start and path ran
// 0.10-0.12 mm ahead of MuJoCo's.
const std::map<std::string, Eigen::Vector3d> kBenchmarkJointOrigins = {
    {"torso_lift_joint", {-0.0869, 0.0, 0.3774}},  {"torso_fixed_joint", {-0.0869, 0.0, 0.3774}},
    {"head_pan_joint", {0.0531, 0.0, 0.603}},      {"head_tilt_joint", {0.1425, 0.0, 0.058}},
    {"shoulder_pan_joint", {0.1195, 0.0, 0.3486}}, {"gripper_axis", {0.1664, 0.0, 0.0}}};
// The finger joints (r, l).
constexpr std::array<const char*, 2> kFingerJointNames = {"r_gripper_finger_joint",
                                                          "l_gripper_finger_joint"};
// The MJCF's finger joints (class robot0:fetchGripper): armature 100 kg, damping 1000 N s/m,
// soft limits with solreflimit (0.01, 1) and solimplimit (0.99, 0.999, 0.01), and MuJoCo 2.2.2's
// dof_invweight0 of both (measured on the Gymnasium-Robotics Fetch scenes).
constexpr double kFingerArmature_kg = 100.0;
constexpr double kFingerDamping_N_s_m = 1000.0;
constexpr SoftConstraintParameters kFingerLimitParameters{0.01, 1.0, 0.99, 0.999, 0.01, 0.5, 2.0};
constexpr double kBenchmarkFingerDofInverseWeight = 0.00972634968;
// The MJCF's finger mass properties.
constexpr double kBenchmarkFingerMass_kg = 4.0;
constexpr double kBenchmarkFingerInertia_kg_m2 = 0.1;

UrdfLoadOptions fetch_load_options(const FetchRobotOptions& options) {
  UrdfLoadOptions load;
  load.X_WRoot = Eigen::Isometry3d::Identity();
  load.X_WRoot.translation() = options.p_WBase;
  load.joint_origin_overrides = kBenchmarkJointOrigins;
  if (options.exact_mujoco_joints) {
    load.base_slide_joints = true;
    load.base_slide_damping = kBenchmarkBaseSlideDamping;
    load.joint_overrides["torso_lift_joint"] = kBenchmarkTorsoJoint;
    load.soft_limit_joints.insert("torso_lift_joint");
  } else {
    load.locked_joints["torso_lift_joint"] = options.torso_position_m;
  }
  if (options.block_gripper && !options.exact_mujoco_joints) {
    // The approximation welds blocked fingers shut (an alternative to resetting them after each
    // step, as Gymnasium-Robotics' _step_callback does): no finger dofs, servos or limit rows to
    // solve.
    load.locked_joints["r_gripper_finger_joint"] = 0.0;
    load.locked_joints["l_gripper_finger_joint"] = 0.0;
  } else if (options.block_gripper) {
    // The exact model's blocked fingers are the MJCF's: unactuated slides with MuJoCo's soft
    // limits, pushed open by their contacts within a step and reset to 0 after it.
    for (const char* joint : kFingerJointNames) load.soft_limit_joints.insert(joint);
  }
  // The arm's limits are MuJoCo's soft ones (solreflimit, solimplimit at MuJoCo's defaults).
  for (const char* joint : kFetchArmJointNames) load.soft_limit_joints.insert(joint);
  // The armature: as link inertia about the joint axis, unless it is exact (then in the solve).
  if (!options.exact_mujoco_joints) {
    for (const char* joint : kFetchArmJointNames) load.joint_armature[joint] = kArmArmature;
    load.joint_armature["forearm_roll_joint"] = kForearmRollArmature;
  }
  load.excluded_collision_pairs = {{"r_gripper_finger_link", "l_gripper_finger_link"},
                                   {"torso_lift_link", "torso_fixed_link"},
                                   {"torso_lift_link", "shoulder_pan_link"}};
  if (!options.arm_self_collision)
    for (std::size_t i = 0; i < kFetchArmLinkNames.size(); ++i)
      for (std::size_t j = i + 1; j < kFetchArmLinkNames.size(); ++j)
        load.excluded_collision_pairs.emplace_back(kFetchArmLinkNames[i], kFetchArmLinkNames[j]);
  // The benchmark's fingers (MJCF): 4 kg each, CoM (-0.01, 0, 0), inertia 0.1 (the URDF has
  // the real robot's 0.08 kg). Their weight and inertia shape the arm's response: with them the
  // reference Reach trace is followed to 0.3 mm on average instead of 3.7 mm.
  InertialOverride finger_inertial;
  finger_inertial.mass_kg = kBenchmarkFingerMass_kg;
  finger_inertial.p_LC = Eigen::Vector3d(-0.01, 0.0, 0.0);
  finger_inertial.I_C = kBenchmarkFingerInertia_kg_m2 * Eigen::Matrix3d::Identity();
  load.inertial_overrides["r_gripper_finger_link"] = finger_inertial;
  load.inertial_overrides["l_gripper_finger_link"] = finger_inertial;
  // Contacts: MuJoCo's soft pyramids with the robot's solref/solimp (the fingers condim 4).
  load.default_surface.sliding_friction = kRobotFriction;
  load.default_surface.mujoco_contact = mujoco_robot_geom_material();
  SurfaceProperties finger;
  finger.sliding_friction = kRobotFriction;
  finger.torsional_friction_m = kFingerTorsionalFriction;
  finger.mujoco_contact = mujoco_finger_geom_material();
  load.link_surfaces["r_gripper_finger_link"] = finger;
  load.link_surfaces["l_gripper_finger_link"] = finger;
  load.contact_inverse_weights["r_gripper_finger_link"] = kBenchmarkRightFingerInverseWeight;
  load.contact_inverse_weights["l_gripper_finger_link"] = kBenchmarkLeftFingerInverseWeight;
  return load;
}

}  // namespace

std::string FetchRobotOptions::default_fetch_urdf_path() {
  return (data_directory() / "robots" / "fetch.urdf").string();
}

Eigen::Quaterniond FetchRobot::gripper_down_orientation() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
}

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

FetchRobot::FetchRobot(PhysicsWorld& world, const FetchRobotOptions& options) try
    : world_(world), options_(options) {
  model_ =
      load_urdf(options_.urdf_path, world_, MeshLibrary::shared(), fetch_load_options(options_));
  for (int i = 0; i < 7; ++i) arm_joint_indices_[i] = model_->joint_index(kFetchArmJointNames[i]);
  // The exact model's blocked fingers are the MJCF's slide joints, reset after each step. The
  // actuated fingers (PickAndPlace) keep their approximation: 4 kg without the armature, the
  // servo implicit. With the MJCF's armature of 100 and the explicit actuator they close and hold
  // as MuJoCo's to 0.01 mm, but a lifted cube slips out of them several times faster than out
  // of MuJoCo's and drops within 100 steps (docs/physics.md).
  if (!options_.block_gripper || exact_fingers())
    finger_joint_indices_ = {model_->joint_index(kFingerJointNames[0]),
                             model_->joint_index(kFingerJointNames[1])};
  // The exact model's joints of the robot's body: the MJCF's torso (starting at
  // torso_position_m) and the base's slides, with their armature.
  struct BodyJoint {
    int joint = -1;
    double armature = 0.0;
  };
  std::vector<BodyJoint> body_joints;
  int torso_joint = -1;
  if (options_.exact_mujoco_joints) {
    torso_joint = model_->joint_index("torso_lift_joint");
    model_->set_joint_position(torso_joint, options_.torso_position_m);
    model_->update_kinematics();
    body_joints.push_back({torso_joint, kTorsoArmature});
    for (const char* name : kBaseSlideJointNames)
      body_joints.push_back({model_->joint_index(name), 0.0});
  }
  gripper_frame_ = model_->frame_index("gripper_link");
  grip_frame_ = model_->frame_index("grip");

  // Arm: joint damping from the URDF plus forearm_roll's spring, explicit (the armature makes it
  // stable; see JointDampingForces).
  std::vector<JointDrive> arm;
  for (int joint : arm_joint_indices_) {
    JointDrive drive;
    drive.joint = joint;
    drive.damping = model_->joints()[joint].damping;
    if (model_->joints()[joint].name == "forearm_roll_joint")
      drive.stiffness = kForearmRollStiffness;
    arm.push_back(drive);
  }
  for (const BodyJoint& body_joint : body_joints) {
    JointDrive drive;
    drive.joint = body_joint.joint;
    drive.damping = model_->joints()[body_joint.joint].damping;
    arm.push_back(drive);
  }
  if (exact_fingers())
    for (int joint : finger_joint_indices_) {
      JointDrive drive;
      drive.joint = joint;
      drive.damping = kFingerDamping_N_s_m;
      arm.push_back(drive);
    }
  arm_damping_ = std::make_unique<JointDampingForces>(*model_, arm);
  if (options_.exact_mujoco_joints) {
    // MuJoCo's armature on the diagonal of M and its implicit damping (sim/mujoco_joint_inertia).
    std::vector<MujocoJointInertia::Joint> joints;
    for (int joint : arm_joint_indices_) {
      const JointInfo& info = model_->joints()[joint];
      joints.push_back({info.velocity_index,
                        info.name == "forearm_roll_joint" ? kForearmRollArmature : kArmArmature,
                        info.damping});
    }
    for (const BodyJoint& body_joint : body_joints) {
      const JointInfo& info = model_->joints()[body_joint.joint];
      joints.push_back({info.velocity_index, body_joint.armature, info.damping});
    }
    if (exact_fingers())
      for (int joint : finger_joint_indices_)
        joints.push_back(
            {model_->joints()[joint].velocity_index, kFingerArmature_kg, kFingerDamping_N_s_m});
    joint_inertia_ = std::make_unique<MujocoJointInertia>(model_->multibody(), std::move(joints),
                                                          world_.settings().timestep_s);
    world_.contact_solver().add_joint_inertia(joint_inertia_.get());
    // Its free motion too (the weld, drives and soft limits added below are the robot's own
    // rows, as the loader's hard limits are).
    free_motion_ = world_.add_free_motion(joint_inertia_.get());
  }

  // Fingers: MuJoCo position actuators (kp 30000) with the joints' damping, solved implicitly.
  if (!options_.block_gripper) {
    std::vector<JointDrive> fingers;
    for (int joint : finger_joint_indices_) {
      JointDrive drive;
      drive.joint = joint;
      drive.stiffness = kFingerStiffness_N_m;
      drive.damping = model_->joints()[joint].damping;
      drive.lower_limit = model_->joints()[joint].lower;
      drive.upper_limit = model_->joints()[joint].upper;
      fingers.push_back(drive);
    }
    finger_drive_ = std::make_unique<JointSpringDamperConstraint>(*model_, fingers);
    world_.add_multibody_constraint(finger_drive_.get());
  }

  SoftWeldOptions weld;
  if (options_.exact_mujoco_joints) {
    weld.mujoco_orientation_rows = true;
    weld.translation_inverse_weight = kBenchmarkGripperInverseWeight;
  }
  weld_ = std::make_unique<SoftWeldConstraint>(*model_, gripper_frame_, kWeldParameters, weld);
  world_.add_multibody_constraint(weld_.get());

  // The arm's soft limits.
  std::vector<int> limited;
  for (int joint : arm_joint_indices_)
    if (model_->joints()[joint].has_limits) limited.push_back(joint);
  if (torso_joint >= 0) limited.push_back(torso_joint);
  std::vector<double> limit_inverse_weights;
  if (options_.exact_mujoco_joints)
    for (int joint : limited)
      limit_inverse_weights.push_back(kBenchmarkDofInverseWeights.at(model_->joints()[joint].name));
  arm_limits_ = std::make_unique<SoftJointLimitConstraint>(
      *model_, limited, SoftConstraintParameters{}, std::move(limit_inverse_weights));
  world_.add_multibody_constraint(arm_limits_.get());
  if (exact_fingers()) {
    finger_limits_ = std::make_unique<SoftJointLimitConstraint>(
        *model_, std::vector<int>(finger_joint_indices_.begin(), finger_joint_indices_.end()),
        kFingerLimitParameters, std::vector<double>(2, kBenchmarkFingerDofInverseWeight));
    world_.add_multibody_constraint(finger_limits_.get());
  }
} catch (const std::out_of_range& missing) {
  // A URDF without a joint or link that the robot needs (RobotModel's lookups, before anything
  // is added to the world; the loaded model is destroyed and leaves it): the documented
  // std::runtime_error naming the file, not std::out_of_range. Found by fuzzing.
  throw std::runtime_error(options.urdf_path + ": " + missing.what() +
                           ", which the Fetch robot needs");
}

FetchRobot::~FetchRobot() {
  if (free_motion_) world_.remove_free_motion(joint_inertia_.get());
  if (joint_inertia_) world_.contact_solver().remove_joint_inertia(joint_inertia_.get());
  world_.remove_multibody_constraint(weld_.get());
  if (finger_drive_) world_.remove_multibody_constraint(finger_drive_.get());
  world_.remove_multibody_constraint(arm_limits_.get());
  if (finger_limits_) world_.remove_multibody_constraint(finger_limits_.get());
  finger_limits_.reset();
  arm_limits_.reset();
  weld_.reset();
  finger_drive_.reset();
  arm_damping_.reset();
  model_.reset();
}

// ---------------------------------------------------------------------------------------------
// State
// ---------------------------------------------------------------------------------------------

void FetchRobot::set_arm_joint_positions(const std::array<double, 7>& q) {
  for (int i = 0; i < 7; ++i) {
    model_->set_joint_position(arm_joint_indices_[i], q[i]);
    model_->set_joint_velocity(arm_joint_indices_[i], 0.0);
  }
  model_->update_kinematics();
  weld_->set_target(X_WGripper());
}

std::array<double, 7> FetchRobot::arm_joint_positions() const {
  std::array<double, 7> q{};
  for (int i = 0; i < 7; ++i) q[i] = model_->joint_position(arm_joint_indices_[i]);
  return q;
}

Eigen::Isometry3d FetchRobot::X_WGripper() const { return model_->X_WF(gripper_frame_); }

Eigen::Vector3d FetchRobot::p_WGrip() const { return model_->X_WF(grip_frame_).translation(); }

Eigen::Vector3d FetchRobot::v_WGrip() const {
  return model_->point_velocity_W(grip_frame_, p_WGrip());
}

Eigen::Vector2d FetchRobot::finger_positions() const {
  if (finger_joint_indices_[0] < 0) return Eigen::Vector2d::Zero();
  return {model_->joint_position(finger_joint_indices_[0]),
          model_->joint_position(finger_joint_indices_[1])};
}

Eigen::Vector2d FetchRobot::finger_velocities() const {
  if (finger_joint_indices_[0] < 0) return Eigen::Vector2d::Zero();
  return {model_->joint_velocity(finger_joint_indices_[0]),
          model_->joint_velocity(finger_joint_indices_[1])};
}

namespace {

// A weld target at p_WT with the fixed downward orientation.
Eigen::Isometry3d downward_target(const Eigen::Vector3d& p_WT) {
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() = FetchRobot::gripper_down_orientation().toRotationMatrix();
  X_WT.translation() = p_WT;
  return X_WT;
}

// mocap_set_action: the mocap body is put on gripper_link, moved by the action, and its
// quaternion gets (1, 0, 1, 0) added element-wise, which MuJoCo normalises: the target
// orientation is normalise(q_G + sqrt(2) q_down), 41 % of the way from q_down to the gripper's
// (not q_down itself).
Eigen::Isometry3d mocap_target(const Eigen::Isometry3d& X_WG, const Eigen::Vector3d& offset_W) {
  const Eigen::Quaterniond q_down = FetchRobot::gripper_down_orientation();
  Eigen::Quaterniond q_G(X_WG.linear());
  if (q_G.coeffs().dot(q_down.coeffs()) < 0) q_G.coeffs() *= -1.0;  // MuJoCo's xquat is near q_down
  Eigen::Quaterniond q_T(q_G.coeffs() + std::sqrt(2.0) * q_down.coeffs());
  q_T.normalize();
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() = q_T.toRotationMatrix();
  X_WT.translation() = X_WG.translation() + offset_W;
  return X_WT;
}

}  // namespace

void FetchRobot::restore(const JointState& state) {
  model_->set_joint_state(state);
  model_->clear_warm_start();
  clear_applied_impulses(*weld_);
  clear_applied_impulses(*arm_limits_);
  if (finger_limits_) clear_applied_impulses(*finger_limits_);
  weld_->set_target(downward_target(X_WGripper().translation()));
  if (finger_drive_) {
    clear_applied_impulses(*finger_drive_);
    for (int f = 0; f < 2; ++f)
      finger_drive_->drive(f).target_position = model_->joint_position(finger_joint_indices_[f]);
  }
}

// ---------------------------------------------------------------------------------------------
// Control
// ---------------------------------------------------------------------------------------------

Eigen::Vector3d FetchRobot::setup(double gripper_extra_height_m,
                                  const std::optional<Eigen::Vector2d>& p_WTarget_xy) {
  // The benchmark's _env_setup: the weld pulls the grip straight to its target for 10 env steps.
  Eigen::Vector3d p_WT =
      p_WGrip() + Eigen::Vector3d(-0.498, 0.005, -0.431 + gripper_extra_height_m);
  if (p_WTarget_xy) p_WT.head<2>() = *p_WTarget_xy;
  if (finger_drive_)
    for (int f = 0; f < 2; ++f) finger_drive_->drive(f).target_position = 0.0;
  weld_->set_target(downward_target(p_WT));
  world_.step(10 * kSubstepsPerEnvStep - 1);
  const Eigen::Vector3d p_WGrip_before_last_substep = p_WGrip();
  world_.step(1);
  return p_WGrip_before_last_substep;
}

void FetchRobot::set_action(const Eigen::Vector4d& action,
                            const Eigen::Isometry3d* X_WGripper_anchor) {
  const Eigen::Vector4d a = action.cwiseMax(-1.0).cwiseMin(1.0);
  // Re-anchor the weld at the gripper's pose, then offset it (never accumulate).
  const Eigen::Isometry3d X_WG = X_WGripper_anchor ? *X_WGripper_anchor : X_WGripper();
  const Eigen::Vector3d offset_W = kActionScale_m * a.head<3>();
  weld_->set_target(options_.exact_mujoco_joints ? mocap_target(X_WG, offset_W)
                                                 : downward_target(X_WG.translation() + offset_W));
  // As MuJoCo: the control is clipped to [0, 0.2]; the joint limit [0, 0.05] stops the finger.
  if (options_.block_gripper) return;
  for (int f = 0; f < 2; ++f) {
    const double q = model_->joint_position(finger_joint_indices_[f]);
    finger_drive_->drive(f).target_position = std::clamp(q + a[3], 0.0, kFingerControlMax_m);
  }
}

void FetchRobot::step(const Eigen::Vector4d& action, const Eigen::Isometry3d* X_WGripper_anchor) {
  set_action(action, X_WGripper_anchor);
  world_.step(kSubstepsPerEnvStep);
  // The benchmark's _step_callback: blocked fingers are put back at 0 (their velocities kept).
  if (exact_fingers()) {
    for (int joint : finger_joint_indices_) model_->set_joint_position(joint, 0.0);
    model_->update_kinematics();
  }
}

}  // namespace nsr::sim
