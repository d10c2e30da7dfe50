#pragma once
// A general URDF loader: urdfdom description -> btMultiBody with colliders, limits and frames.
//
// - revolute, continuous and prismatic joints become Bullet links; fixed joints (and joints
//   listed in `locked_joints`) merge the child into its parent body, whose mass, centre of mass
//   and inertia are combined; every URDF link stays available as a named frame;
// - inertias come from the URDF (full tensor, diagonalised), never from the collision shapes;
// - joint limits become sim/joint_limit_constraint (except soft_limit_joints, which the
//   caller models); damping is recorded in JointInfo;
// - mesh, box, cylinder and sphere geometry with origins and scale; meshes are collided as
//   convex hulls; mesh paths are relative to the URDF or package://NAME/...;
// - parent-child bodies never collide, nor do the named pairs of `excluded_collision_pairs`.

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "sim/physics_world.h"
#include "sim/robot_model.h"

namespace nsr::sim {

class MeshLibrary;

// A link's mass properties replacing the URDF's <inertial> (see UrdfLoadOptions).
struct InertialOverride {
  double mass_kg = 0.0;
  Eigen::Vector3d p_LC = Eigen::Vector3d::Zero();  // centre of mass in the link frame
  Eigen::Matrix3d I_C = Eigen::Matrix3d::Zero();   // inertia about it, link axes (kg m^2)
};

// How to load a URDF.
// A joint's limits and damping as a simulation model has them, where it differs from the robot
// description (the benchmark's MJCF torso: range [0.0386, 0.3861] m, damping 1e7 N s/m).
struct JointOverride {
  double lower = 0.0;    // rad or m
  double upper = 0.0;    // rad or m
  double damping = 0.0;  // N m s/rad or N s/m
};

struct UrdfLoadOptions {
  // Pose of the root link in world; the root is fixed there.
  Eigen::Isometry3d X_WRoot = Eigen::Isometry3d::Identity();
  // Moving joints held at a position: they are turned into fixed joints at that value.
  std::map<std::string, double> locked_joints;
  // Limited joints whose limits the caller models itself (JointInfo::soft_limits, e.g. with
  // sim/soft_joint_limit_constraint): they get no hard limit constraint and no projection.
  std::set<std::string> soft_limit_joints;
  // Rotor inertia (armature, kg m^2) added about a revolute joint's axis to its child body, as
  // MuJoCo's joint armature (approximated: Bullet has none; see docs/physics.md).
  std::map<std::string, double> joint_armature;
  // MuJoCo's mobile base (the benchmark's MJCF): the root link moves on three slide joints along
  // the root frame's x, y and z (named base_slide_x, base_slide_y, base_slide_z; no limits,
  // this damping each), instead of being fixed at X_WRoot. Its colliders then touch the world.
  bool base_slide_joints = false;
  double base_slide_damping = 0.0;  // N s/m
  // Limits and damping used instead of the URDF's for the named (limited, moving) joints.
  std::map<std::string, JointOverride> joint_overrides;
  // Joint origins (the translation of parent_to_joint_origin_transform, m) used instead of the
  // URDF's for the named joints: the benchmark's MJCF rounds the Fetch's to 0.1 mm. Naming a
  // joint the URDF does not have is an error.
  std::map<std::string, Eigen::Vector3d> joint_origin_overrides;
  // Mass properties used instead of the URDF's for the named links (a simulation model may
  // differ from the robot description, as the benchmark's fingers do).
  std::map<std::string, InertialOverride> inertial_overrides;
  // Pairs of link names that never collide (besides parent-child pairs, which never do).
  std::vector<std::pair<std::string, std::string>> excluded_collision_pairs;
  // Whether non-adjacent bodies of the robot collide with each other.
  bool self_collision = true;
  // Surface of every collider, unless `link_surfaces` names its link.
  SurfaceProperties default_surface;
  std::map<std::string, SurfaceProperties> link_surfaces;
  // package://NAME/... resolves to package_directories[NAME]/...; unknown packages resolve to
  // the folder above the URDF's folder (so package://x/meshes/a.obj finds <repo>/meshes/a.obj).
  std::map<std::string, std::string> package_directories;
  // Collision margin of every convex shape (m); MuJoCo's geom margin is 0.001. Shapes are grown
  // by it, so that Bullet's contact distance is MuJoCo's distance less the margin.
  double collision_margin_m = 0.001;
  // MuJoCo contact inverse weights (invweight0, 1/kg) used instead of the computed ones
  // (RobotModel::mujoco_inverse_weight) for the named links' colliders.
  std::map<std::string, double> contact_inverse_weights;
};

// Loads `urdf_path` into `world`. Throws std::runtime_error whose message names the file and the
// offending element: missing file, malformed XML, unknown joint type, missing mesh, mesh without
// triangles, non-positive mass, invalid inertia, moving link without mass.
std::unique_ptr<RobotModel> load_urdf(const std::string& urdf_path, PhysicsWorld& world,
                                      MeshLibrary& meshes, const UrdfLoadOptions& options = {});

}  // namespace nsr::sim
