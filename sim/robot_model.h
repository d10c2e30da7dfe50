#pragma once
// An articulated robot loaded from a URDF into the Bullet world: its links (bodies), joints,
// named frames and visuals, and the kinematic queries the controllers and tasks need.

#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btMatrix3x3.h>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btTransform.h>
#include <LinearMath/btVector3.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/physics_world.h"

class btMultiBody;
class btMultiBodyLinkCollider;
class btMultiBodyConstraint;

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// Description types
// ---------------------------------------------------------------------------------------------

// The kinds of moving joint a robot can have (fixed joints are merged into their parent body).
enum class JointType { kRevolute, kContinuous, kPrismatic };

// One moving (1-DoF) joint of the robot.
struct JointInfo {
  std::string name;  // URDF joint name
  JointType type = JointType::kRevolute;
  int bullet_link = -1;      // index of the Bullet link this joint moves
  int velocity_index = -1;   // index into btMultiBody::getVelocityVector() (6 + dof offset)
  bool has_limits = false;   // revolute and prismatic joints; continuous have none
  double lower = 0.0;        // rad or m
  double upper = 0.0;        // rad or m
  double damping = 0.0;      // URDF <dynamics damping> (N m s/rad or N s/m)
  double effort = 0.0;       // URDF effort limit (informational)
  bool soft_limits = false;  // limits modelled by a soft constraint: no hard limit, no projection
};

// A named frame rigidly attached to one Bullet body: every URDF link becomes one (links joined
// by fixed joints share a body).
struct FrameInfo {
  std::string name;      // URDF link name
  int bullet_link = -1;  // Bullet link index of the body it rides on (-1 = base)
  Eigen::Isometry3d X_IF = Eigen::Isometry3d::Identity();  // frame F in the body's inertial frame I
};

// The geometry of a visual or collision element.
struct GeometryInfo {
  enum class Kind { kMesh, kBox, kCylinder, kSphere };
  Kind kind = Kind::kBox;
  std::string mesh_path;  // resolved path (kMesh)
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // full sizes (kBox)
  double radius = 0.0;                                 // kCylinder, kSphere
  double length = 0.0;                                 // kCylinder, along its z
};

// One visual element of the robot, for the renderer's scene snapshot.
struct VisualInfo {
  int frame = -1;                                          // index into frames()
  Eigen::Isometry3d X_FV = Eigen::Isometry3d::Identity();  // visual V in its frame F
  GeometryInfo geometry;
  Eigen::Vector4d rgba{0.8, 0.8, 0.8, 1.0};
};

// Positions and velocities of every moving joint (joints() order), for saving and restoring.
struct JointState {
  std::vector<double> positions;
  std::vector<double> velocities;
};

// ---------------------------------------------------------------------------------------------
// RobotModel
// ---------------------------------------------------------------------------------------------

// Owns the btMultiBody, its colliders and its joint-limit constraints, and removes them from the
// world on destruction (the world must outlive the model). Built by load_urdf().
class RobotModel : public PhysicsWorld::SubstepListener {
 public:
  RobotModel(PhysicsWorld& world, std::string name);
  ~RobotModel() override;
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  // ------------------------------------------------------------------ structure
  const std::string& name() const { return name_; }
  const std::vector<JointInfo>& joints() const { return joints_; }
  const std::vector<FrameInfo>& frames() const { return frames_; }
  const std::vector<VisualInfo>& visuals() const { return visuals_; }
  // Index of the joint / frame with that name; throws std::out_of_range naming it.
  int joint_index(const std::string& joint_name) const;
  int frame_index(const std::string& frame_name) const;
  bool has_frame(const std::string& frame_name) const;
  // Collision object of the body carrying a frame (nullptr if that body has no collision).
  const btMultiBodyLinkCollider* collider_of_frame(int frame) const;

  // ------------------------------------------------------------------ state
  double joint_position(int joint) const;
  double joint_velocity(int joint) const;
  // Sets a joint position / velocity. Call update_kinematics() after a batch of changes.
  void set_joint_position(int joint, double q);
  void set_joint_velocity(int joint, double qdot);
  // The whole joint state, and restoring it (then the kinematics are updated).
  JointState joint_state() const;
  void set_joint_state(const JointState& state);
  // Forgets the impulses the joint-limit rows carry from substep to substep (warm starting).
  void clear_warm_start();
  // Recomputes link and collider poses from the joint positions. The world's substeps do it
  // themselves (after_substep); call it after setting joint positions by hand.
  void update_kinematics();
  // SubstepListener: projects the joints into their limits and keeps the link poses current.
  void after_substep() override;
  // Puts every limited joint back inside its limits and stops its velocity into the limit.
  // Bullet's limit rows are iterative: a finger pressed onto the table and dragged sideways can
  // out-pull them by kilonewtons before the solver converges; the projection makes the limits
  // hold as a converged solve would (docs/physics.md).
  void project_joint_limits();

  // ------------------------------------------------------------------ kinematics
  // Pose of a frame in world.
  Eigen::Isometry3d X_WF(int frame) const;
  // World velocity of the point p_WP fixed to the body carrying `frame`.
  Eigen::Vector3d point_velocity_W(int frame, const Eigen::Vector3d& p_WP) const;
  // World angular velocity of the body carrying `frame`.
  Eigen::Vector3d angular_velocity_W(int frame) const;
  // M^-1 f for a generalised force f (6 + dofs) in the present configuration; with MuJoCo's
  // armature, (M + A)^-1 f, while a solve applies it (sim/mujoco_joint_inertia).
  void inverse_mass_times(const btScalar* force, btScalar* result);
  // MuJoCo's invweight0 of a Bullet link at the point p_WP in the present configuration: the mean
  // over the world axes of the diagonal of J M^-1 J^T, translation then rotation.
  Eigen::Vector2d mujoco_inverse_weight(int bullet_link, const Eigen::Vector3d& p_WP);
  // MuJoCo's dof_invweight0 of a joint in the present configuration: (M^-1)_ii.
  double mujoco_dof_inverse_weight(int joint);

  // ------------------------------------------------------------------ Bullet access for sim/
  btMultiBody& multibody() { return *multibody_; }
  const btMultiBody& multibody() const { return *multibody_; }
  PhysicsWorld& world() { return world_; }

  // ------------------------------------------------------------------ building (load_urdf)
  void set_multibody(btMultiBody* multibody);  // takes ownership; adds it to the world
  // Places the fixed base (set_joint_state puts it back there).
  void set_base_transform(const btTransform& X_WBase);
  void add_collider(btMultiBodyLinkCollider* collider, int bullet_link);  // takes ownership
  void add_constraint(btMultiBodyConstraint* constraint);  // takes ownership; adds to the world
  void add_joint(JointInfo joint);
  void add_frame(FrameInfo frame);
  void add_visual(VisualInfo visual);

 private:
  // Fills a 1-row constraint Jacobian for a world direction (angular or linear) at a point.
  double project_velocity(int bullet_link, const Eigen::Vector3d& p_WP, const btVector3& angular,
                          const btVector3& linear) const;

  PhysicsWorld& world_;
  std::string name_;
  btMultiBody* multibody_ = nullptr;
  btTransform base_transform_;                       // the fixed base's pose (set_base_transform)
  std::vector<btMultiBodyLinkCollider*> colliders_;  // owned
  std::map<int, btMultiBodyLinkCollider*> collider_by_link_;
  std::vector<btMultiBodyConstraint*> constraints_;  // owned (joint limits)
  std::vector<JointInfo> joints_;
  std::vector<FrameInfo> frames_;
  std::vector<VisualInfo> visuals_;
  std::map<std::string, int> joint_by_name_;
  std::map<std::string, int> frame_by_name_;

  // Scratch space for Bullet's kinematics and Jacobians (sized once, reused).
  mutable btAlignedObjectArray<btScalar> scratch_r_;
  mutable btAlignedObjectArray<btVector3> scratch_v_;
  mutable btAlignedObjectArray<btMatrix3x3> scratch_m_;
  mutable btAlignedObjectArray<btScalar> jacobian_;
  btAlignedObjectArray<btQuaternion> world_to_local_;
  btAlignedObjectArray<btVector3> local_origin_;
};

// Sets every row's remembered (warm-start) impulse of a constraint to zero.
void clear_applied_impulses(btMultiBodyConstraint& constraint);

}  // namespace nsr::sim
