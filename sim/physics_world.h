#pragma once
// The Bullet multibody world of the project: gravity, the fixed 0.002 s step, solver settings,
// collision filtering, and static and free primitive bodies (table, floor, object).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/contact_material.h"

class btMultiBodyDynamicsWorld;
class btCollisionObject;
class btCollisionShape;
class btRigidBody;
class btMultiBodyConstraint;

namespace nsr::sim {

class MujocoJointInertia;

class CollisionDispatcher;
class CollisionFilter;
class MujocoContactSolver;
struct ContactBody;
struct BulletWorldParts;

// ---------------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------------

// Physics settings of the world. The defaults are the benchmark's (see docs/physics.md).
struct WorldSettings {
  Eigen::Vector3d gravity_W{0.0, 0.0, -9.81};  // m/s^2
  double timestep_s = 0.002;                   // one physics substep
  // Solve each substep's rows by MuJoCo's Newton method (sim/primal_newton_solver) where every
  // row and body is one it can take (a multibody with MuJoCo's joint inertia, free rigid bodies,
  // no Bullet contacts): converged, as MuJoCo's; elsewhere, and when false, Bullet's
  // sequential-impulse sweeps.
  bool newton_solver = true;
  // Sequential-impulse iterations per substep (docs/physics.md).
  int solver_iterations = 10;
  // Start the robot's constraint rows (weld, servos, limits) from the previous substep's
  // impulses: they change little from one substep to the next, so fewer iterations are needed.
  bool warm_start_robot_constraints = true;
  // Contact error reduction (fraction of penetration removed per substep).
  double contact_erp = 0.2;
  // Penetration allowed before contacts push back (m).
  double linear_slop_m = 0.0;
  // Skip Bullet's narrowphase of a pair while it is proven apart (sim/collision_dispatcher): the
  // same contacts, and results bit for bit, in less time. false: every pair every substep.
  bool skip_apart_pairs = true;
};

// Surface properties of a body (combined between two bodies with the max rule, as MuJoCo).
struct SurfaceProperties {
  double sliding_friction = 1.0;
  double torsional_friction_m = 0.0;  // Bullet's spinning friction
  double rolling_friction_m = 0.0;
  double restitution = 0.0;
  // With a material, the body's contacts with every other body that has one are MuJoCo's soft
  // pyramidal contacts (sim/mujoco_contact_solver.h) instead of Bullet's; the fields above are
  // then unused for those contacts.
  std::optional<ContactMaterial> mujoco_contact;
};

// Handle of a primitive body added to the world.
struct BodyHandle {
  int index = -1;
};

// ---------------------------------------------------------------------------------------------
// PhysicsWorld
// ---------------------------------------------------------------------------------------------

// Owns the Bullet world and every shape and body in it; steps it with a fixed timestep.
class PhysicsWorld {
 public:
  explicit PhysicsWorld(const WorldSettings& settings = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // ------------------------------------------------------------------ stepping
  // Advances `substeps` fixed steps of settings().timestep_s.
  void step(int substeps = 1);
  // Simulated time since construction (s).
  double time_s() const { return time_s_; }
  const WorldSettings& settings() const { return settings_; }

  // ------------------------------------------------------------------ bodies
  // The floor: a static slab whose top is the plane z = height (100 m across; a plane for MuJoCo's
  // contacts).
  BodyHandle add_ground_plane(double height_m, const SurfaceProperties& surface = {});
  // A static box (a table) with its centre at p_WB and the given half-extents.
  BodyHandle add_static_box(const Eigen::Vector3d& p_WB, const Eigen::Vector3d& half_extents_m,
                            const SurfaceProperties& surface = {});
  // A free box (the cube) of the given mass with its pose X_WB.
  BodyHandle add_free_box(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& half_extents_m,
                          double mass_kg, const SurfaceProperties& surface = {});
  // A free cylinder along its z (the puck) of the given mass with its pose X_WB.
  BodyHandle add_free_cylinder(const Eigen::Isometry3d& X_WB, double radius_m, double half_height_m,
                               double mass_kg, const SurfaceProperties& surface = {});
  // Pose and velocities of a free body.
  Eigen::Isometry3d body_pose(BodyHandle body) const;
  Eigen::Vector3d body_linear_velocity(BodyHandle body) const;
  Eigen::Vector3d body_angular_velocity(BodyHandle body) const;
  // Places a free body and sets its velocities to zero.
  void set_body_pose(BodyHandle body, const Eigen::Isometry3d& X_WB);
  // Sets a free body's linear and angular velocity (world frame, m/s and rad/s).
  void set_body_velocity(BodyHandle body, const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_W);

  // ------------------------------------------------------------------ collision filtering
  // Never generate contacts between these two collision objects (also drops a pair the
  // broadphase already holds).
  void exclude_collision_pair(const btCollisionObject* a, const btCollisionObject* b);
  // Removes every exclusion involving `object` (call before destroying it).
  void forget_collision_object(const btCollisionObject* object);
  // Forgets every cached contact (and its warm-start impulses) and rebuilds the broadphase from
  // scratch, objects in their original order, so that what follows a reset does not depend on
  // what came before it, to the last bit (the broadphase tree's shape, which depends on its
  // history, orders the contacts the solver visits).
  void reset_collision_state();
  // Number of contact points found in the last substep (for benchmarks).
  int contact_point_count() const;

  // ------------------------------------------------------------------ MuJoCo's contacts
  // Gives a collider MuJoCo's contacts (sim/mujoco_contact_solver.h). Bodies added with a
  // SurfaceProperties that has a mujoco_contact material are registered already.
  void set_mujoco_contact(const btCollisionObject* object, const ContactBody& body);
  // The solver, with the last substep's MuJoCo contact counts.
  // The narrowphase's dispatcher (its counts of skipped and processed pairs).
  const CollisionDispatcher& collision_dispatcher() const;
  const MujocoContactSolver& contact_solver() const;
  MujocoContactSolver& contact_solver();
  // Has `inertia` (not owned) step its multibody's free motion instead of Bullet's
  // articulated-body pass (sim/multibody_world), where nothing on the multibody reads that pass:
  // every link collider has MuJoCo's contacts (set_mujoco_contact) and every multibody constraint
  // on it in the world is a RobotRowConstraint (constraints added later must be too). Returns
  // whether it does; where not, Bullet's pass stays.
  bool add_free_motion(MujocoJointInertia* inertia);
  void remove_free_motion(const MujocoJointInertia* inertia);

  // ------------------------------------------------------------------ raw access for sim/
  btMultiBodyDynamicsWorld& bullet_world();
  // Keeps a shape alive as long as the world.
  btCollisionShape* own_shape(std::unique_ptr<btCollisionShape> shape);
  // Adds / removes a multibody constraint (owned by the caller) to / from the Bullet world.
  void add_multibody_constraint(btMultiBodyConstraint* constraint);
  void remove_multibody_constraint(btMultiBodyConstraint* constraint);
  // The Bullet body of a primitive body.
  btRigidBody& rigid_body(BodyHandle body);

  // Something told before every substep (controllers that compute per-substep state).
  class SubstepListener {
   public:
    virtual ~SubstepListener() = default;
    // Called before each substep with the substep length.
    virtual void before_substep(double /*dt_s*/) {}
    // Called after each substep.
    virtual void after_substep() {}
  };
  void add_substep_listener(SubstepListener* listener);
  void remove_substep_listener(SubstepListener* listener);

 private:
  // A static box; `mujoco_box`: a box for MuJoCo's contacts (ContactGeom::box), else a plane (its
  // top face, ContactGeom::plane).
  BodyHandle add_fixed_box(const Eigen::Vector3d& p_WB, const Eigen::Vector3d& half_extents_m,
                           const SurfaceProperties& surface, bool mujoco_box);
  // `mujoco_box`, `mujoco_plane`: the body is a box, or a plane, for MuJoCo's contacts
  // (ContactGeom::box, ContactGeom::plane).
  BodyHandle add_rigid_body(std::unique_ptr<btCollisionShape> shape, const Eigen::Isometry3d& X_WB,
                            double mass_kg, const SurfaceProperties& surface, bool mujoco_box,
                            bool mujoco_plane = false);

  WorldSettings settings_;
  std::unique_ptr<BulletWorldParts> parts_;
  std::vector<SubstepListener*> listeners_;
  double time_s_ = 0.0;
};

}  // namespace nsr::sim
