#pragma once
// Bullet's multibody sequential-impulse solver with MuJoCo's soft, pyramidal contacts.
//
// Bullet turns a contact point into a rigid normal row (with error reduction) and two friction
// rows clamped to mu times the normal impulse: a finger pressed onto the table sticks until the
// pull exceeds mu N. MuJoCo's contacts are soft: each contact of dimension n is 2 (n - 1)
// unilateral pyramid edges e = n +- mu_k t_k (t_3 the torsional axis where condim is 4), each
// solved for an impulse f >= 0 of the soft-constraint problem
//   (A + R) f = v_target - J_e v_free,   v_target = J_e v + dt a_ref,   a_ref = -b J_e v - k d r,
// with r the contact's distance less its margin, d MuJoCo's impedance of r and R the pyramid's
// regulariser (sim/contact_material.h). Under a steady tangential load the regulariser lets a
// contact creep (a finger slides on the table) at a rate set by solref/solimp, as in MuJoCo.
//
// MujocoContactSolver poses exactly these rows to Bullet's solver for every contact between two
// colliders that both carry a ContactBody, so that they are solved together with the weld, the
// servos, the limits and the remaining (Bullet) contacts. Each contact point's edges start from
// the impulses of the same point in the previous substep (warm starting, as MuJoCo's solver
// starts from the previous acceleration), which lets the solver's few iterations per substep
// converge over a quasi-static press. See docs/physics.md.

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>

#include <Eigen/Geometry>
#include <unordered_map>
#include <vector>

#include "sim/contact_material.h"
#include "sim/primal_newton_solver.h"

class btCollisionObject;
class btMultiBody;
class btMultiBodyDynamicsWorld;
class btManifoldPoint;

namespace nsr::sim {
class MujocoJointInertia;
}

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// What the solver knows of the colliders
// ---------------------------------------------------------------------------------------------

// One MuJoCo geom: its parameters, its body's invweight0 and whether it is a box.
struct ContactGeom {
  ContactMaterial material;
  // MuJoCo's body_invweight0 (translation, 1/kg) of the geom's body: the mean of the diagonal of
  // J M^-1 J^T over the three world axes at its centre of mass, in the model's reference
  // configuration (0 for static bodies, 1/m for a free body).
  double inverse_weight = 0.0;
  // A MuJoCo box. MuJoCo 2.2's box-box collider (mjc_BoxBox) reports half the penetration of a
  // face contact as its distance; two boxes' contacts are given the same.
  bool box = false;
  // A MuJoCo plane (the floor; here the top face of a fixed box). Its contacts with a convex mesh
  // (a Bullet convex hull) are MuJoCo's plane-mesh ones (mjc_PlaneConvex), not Bullet's: the
  // vertex deepest below the plane, then up to two more of the vertices within the margin that
  // lie at least 0.3 x the mesh's bounding radius from the first (MuJoCo's maxplanemesh = 3 and
  // tolplanemesh; in vertex order, as MuJoCo searches a mesh without its vertex graph).
  bool plane = false;
};

// MuJoCo's plane-mesh contact points of a hull (vertices p_HV in the frame X_WH) against the plane
// through p_WP with unit normal n_W (pointing out of the plane's solid), for the pair's margin,
// written to `points` (cleared first; at most 3): each point's vertex and its distance to the
// plane (MuJoCo's con->dist).
struct PlaneMeshPoint {
  Eigen::Vector3d p_WV;     // the vertex
  Eigen::Vector3d p_HV;     // the vertex in the hull's frame
  double distance_m = 0.0;  // n . (p_WV - p_WP), below the margin
};
void plane_mesh_points(const std::vector<Eigen::Vector3d>& p_HV, const Eigen::Isometry3d& X_WH,
                       const Eigen::Vector3d& p_WP, const Eigen::Vector3d& n_W, double margin_m,
                       std::vector<PlaneMeshPoint>& points);

// A collider that takes part in MuJoCo's contacts: one geom, or one per child shape of a
// compound (a body merged from several links, such as a gripper with welded fingers, keeps each
// link's own parameters).
struct ContactBody {
  ContactGeom geom;
  std::vector<ContactGeom> parts;  // by Bullet's child index; empty: `geom` everywhere
  // The geom of a contact point's shape part (Bullet's child index for a compound).
  const ContactGeom& geom_of_part(int index) const {
    return index >= 0 && index < static_cast<int>(parts.size()) ? parts[index] : geom;
  }
};

// MuJoCo's distance less the margin (r of the soft-constraint law) of a Bullet contact between
// two geoms, from Bullet's distance between their grown shapes; and whether MuJoCo has the
// contact at all (its distance is below the margin).
struct MujocoContactDistance {
  bool active = false;
  double r = 0.0;
};
MujocoContactDistance mujoco_contact_distance(double bullet_distance, const ContactGeom& a,
                                              const ContactGeom& b);

// ---------------------------------------------------------------------------------------------
// The solver
// ---------------------------------------------------------------------------------------------

// The solver of the project's worlds (sim/physics_world).
class alignas(16) MujocoContactSolver : public btMultiBodyConstraintSolver {
 public:
  BT_DECLARE_ALIGNED_ALLOCATOR();

  // ------------------------------------------------------------------ colliders
  // Every contact between two colliders that both have a ContactBody is MuJoCo's.
  void set_contact_body(const btCollisionObject* object, const ContactBody& body);
  // Forgets a collider (call before destroying it).
  void forget_contact_body(const btCollisionObject* object);
  // The collider's ContactBody, or nullptr.
  const ContactBody* contact_body(const btCollisionObject* object) const;
  // Whether two colliders are a MuJoCo plane against a convex mesh or a compound of them, whose
  // contacts the solver makes itself (plane_mesh_points), not from Bullet's points.
  bool is_plane_mesh_pair(const btCollisionObject* a, const btCollisionObject* b) const;
  // Whether two colliders are a cylinder against a box or a compound of boxes, which MuJoCo
  // collides by its general convex collision (sim/mujoco_convex_collision: one MPR point per
  // geom pair), so the solver makes their contacts itself, not from Bullet's points.
  bool is_convex_pair(const btCollisionObject* a, const btCollisionObject* b) const;
  // Either of the two: the pairs whose Bullet narrowphase the dispatcher skips.
  bool makes_own_contacts(const btCollisionObject* a, const btCollisionObject* b) const {
    return is_plane_mesh_pair(a, b) || is_convex_pair(a, b);
  }

  // ------------------------------------------------------------------ per substep
  // Remembers every multibody's joint velocities at the start of a substep (before gravity and the
  // joint forces act): MuJoCo's reference acceleration damps J v at the start of the step, not
  // the solver's J v_free. Call before each stepSimulation.
  void remember_start_velocities(btMultiBodyDynamicsWorld& world);
  // Forgets the previous substep's contact impulses (a reset: the next substep starts cold).
  void clear_warm_start();

  // ------------------------------------------------------------------ joint-space inertia
  // Gives a multibody MuJoCo's armature and implicit damping in every solve (not owned; remove
  // it before destroying it).
  void add_joint_inertia(MujocoJointInertia* inertia);
  void remove_joint_inertia(const MujocoJointInertia* inertia);
  // The multibody's joint inertia, or nullptr.
  MujocoJointInertia* joint_inertia(const btMultiBody* multibody) const;
  // The multibody's joint inertia while a solve is under way, or nullptr.
  const MujocoJointInertia* active_joint_inertia(const btMultiBody* multibody) const;

  // ------------------------------------------------------------------ free bodies' damping
  // Gives a free rigid body MuJoCo's implicit free-joint damping (N s/m and N m s/rad on its six
  // dofs) on the solve's velocity change: MuJoCo's Euler step moves it by the constraint forces
  // (and gravity) through M + dt D, not M (sim/free_body_damping damps the velocity itself).
  void set_free_body_damping(const btRigidBody* body, double damping);
  void forget_free_body_damping(const btRigidBody* body);

  // ------------------------------------------------------------------ the solve
  // Solves all rows of a substep together by MuJoCo's Newton method (sim/primal_newton_solver)
  // instead of Bullet's sequential-impulse sweeps, where every row is one it can take (soft rows
  // on multibodies with a MujocoJointInertia and on free rigid bodies). Off until set; a
  // PhysicsWorld sets it from WorldSettings::newton_solver (on by default).
  void set_newton_solver(bool on) { newton_solver_ = on; }
  // Substeps solved by Newton's method and the Newton iterations they took (since construction).
  long newton_substeps() const { return newton_substeps_; }
  long newton_iterations() const { return newton_iterations_; }
  // Sweeps the rows with Bullet's own solveSingleIteration instead (the same results bit for bit;
  // for tests).
  void use_bullet_sweep(bool use) { bullet_sweep_ = use; }

  // ------------------------------------------------------------------ the last substep
  // Number of MuJoCo contact points and of their pyramid-edge rows.
  int mujoco_contact_count() const { return static_cast<int>(previous_contacts_.size()); }
  int mujoco_row_count() const { return static_cast<int>(previous_impulses_.size()); }
  // One MuJoCo contact of the last substep: the two colliders, MuJoCo's r, the point, the normal
  // (from B into A) and the sum of its edge forces (N; the normal force).
  struct ContactReport {
    const btCollisionObject* object_a;
    const btCollisionObject* object_b;
    double r;
    btVector3 p_WC;
    btVector3 normal_W;
    double normal_force_N;
  };
  ContactReport contact_report(int contact) const;

 protected:
  // Bullet's setup for the other contacts and constraints, then MuJoCo's rows for ours.
  btScalar solveGroupCacheFriendlySetup(btCollisionObject** bodies, int numBodies,
                                        btPersistentManifold** manifoldPtr, int numManifolds,
                                        btTypedConstraint** constraints, int numConstraints,
                                        const btContactSolverInfo& infoGlobal,
                                        btIDebugDraw* debugDrawer) override;
  // One sequential-impulse sweep over the rows, in Bullet's order and with Bullet's arithmetic
  // (the same results bit for bit), but with each multibody row's loops over its moving dofs
  // only (a fixed base's six entries are 0) and fused (sim/mujoco_contact_solver_iteration.cpp).
  btScalar solveSingleIteration(int iteration, btCollisionObject** bodies, int numBodies,
                                btPersistentManifold** manifoldPtr, int numManifolds,
                                btTypedConstraint** constraints, int numConstraints,
                                const btContactSolverInfo& infoGlobal,
                                btIDebugDraw* debugDrawer) override;
  // With the Newton solver on and every row one it can take: all rows solved together
  // (sim/primal_newton_solver, mujoco_contact_solver_newton.cpp); else Bullet's sweeps.
  btScalar solveGroupCacheFriendlyIterations(btCollisionObject** bodies, int numBodies,
                                             btPersistentManifold** manifoldPtr, int numManifolds,
                                             btTypedConstraint** constraints, int numConstraints,
                                             const btContactSolverInfo& infoGlobal,
                                             btIDebugDraw* debugDrawer) override;
  // Keeps our rows' impulses for the next substep's warm start, then Bullet's finish for its own
  // rows only: ours need no write-back (their impulses are already in the bodies' velocities).
  btScalar solveGroupCacheFriendlyFinish(btCollisionObject** bodies, int numBodies,
                                         const btContactSolverInfo& infoGlobal) override;

 private:
  // One side of a contact row: a multibody link, a dynamic rigid body or something fixed.
  struct RowSide {
    btMultiBody* multibody = nullptr;
    int link = -1;
    int solver_body = -1;  // rigid or fixed bodies: index into m_tmpSolverBodyPool
  };
  // The Jacobian terms of one side of a row.
  struct SideTerms {
    double inverse_mass = 0.0;     // the side's part of A = J M^-1 J^T
    double start_velocity = 0.0;   // J v at the start of the substep
    double solver_velocity = 0.0;  // J v_free, as the solver starts
  };
  // A contact point and its rows, for warm starting the next substep.
  struct ContactRecord {
    const btCollisionObject* object_a;
    const btCollisionObject* object_b;
    int part_a;
    int part_b;
    btVector3 p_AC;  // the point in A's frame (Bullet's local point on A)
    int first_row;   // into the impulses
    int row_count;
    double r;
    btVector3 p_WC;
    btVector3 normal_W;
    double normal_force_N;  // filled when the substep is solved
  };

  // The side of a row for a collision object.
  RowSide row_side(btCollisionObject& object, const btContactSolverInfo& info);
  // Adds MuJoCo's plane-mesh contacts (plane_mesh_points) of a convex hull on a plane, one of A
  // and B each.
  void add_plane_mesh_contacts(btCollisionObject* object_a, btCollisionObject* object_b,
                               const ContactBody& body_a, const ContactBody& body_b,
                               const RowSide& a, const RowSide& b, const btContactSolverInfo& info);
  // Adds MuJoCo's convex contacts (mujoco_convex_contact) of a cylinder with each box of the
  // other collider, one of A and B each.
  void add_convex_contacts(btCollisionObject* object_a, btCollisionObject* object_b,
                           const ContactBody& body_a, const ContactBody& body_b, const RowSide& a,
                           const RowSide& b, const btContactSolverInfo& info);
  // Adds the rows of one MuJoCo contact between A and B (normal from B into A) with MuJoCo's
  // distance less margin r; warm-starts them from the previous substep's matching contact.
  void add_contact(const btCollisionObject* object_a, const btCollisionObject* object_b,
                   const RowSide& a, const RowSide& b, const ContactPairParameters& pair,
                   double inverse_weight, double r, const btManifoldPoint& point,
                   const btContactSolverInfo& info);
  // Adds one edge row: linear direction `linear_W` and angular axis `angular_W` (for A; B gets
  // their negatives) at p_WC, with regulariser R and the position part of a_ref (-k d r).
  void add_edge_row(const RowSide& a, const RowSide& b, const btVector3& p_WC,
                    const btVector3& linear_W, const btVector3& angular_W, double regulariser,
                    double damping, double a_ref_position, const btContactSolverInfo& info);
  // Fills one side's Jacobian into the row (A: +directions, B: -directions).
  SideTerms fill_side(btMultiBodySolverConstraint& row, const RowSide& side, bool is_a,
                      const btVector3& p_WC, const btVector3& linear_W, const btVector3& angular_W);
  // Replaces the M^-1 J^T of rows [first, end) on multibodies with a joint inertia by
  // (M + A)^-1 J^T, with their A_ii, rhs and cfm, and their warm-start impulse's velocity change.
  void correct_rows(btAlignedObjectArray<btMultiBodySolverConstraint>& rows, int first);
  // One side of such a row; returns the change of the side's J M^-1 J^T.
  double correct_row_side(btMultiBodySolverConstraint& row, btMultiBody* multibody,
                          int jacobian_index, int velocity_index);
  // Bullet's resolveSingleConstraintRowGeneric, operation for operation, over the moving dofs of
  // a multibody side; returns the row's velocity change.
  btScalar resolve_row(btMultiBodySolverConstraint& row);
  // Poses this substep's rows to newton_ and solves them; false (nothing changed) where a row
  // or a body is not one it can take.
  bool solve_by_newton();
  // The previous substep's record of the same contact point, or nullptr.
  const ContactRecord* previous_contact(const ContactRecord& contact) const;
  // Starts a row from an impulse: applies its velocity change to both sides.
  void warm_start_row(btMultiBodySolverConstraint& row, double impulse);
  // A row's velocity change J dv on one of its sides (a multibody link: over its moving dofs; or
  // a solver body), as Bullet's resolveSingleConstraintRowGeneric sums it
  // (mujoco_contact_solver_iteration.cpp).
  btScalar side_velocity(const btMultiBody* multibody, int jacobian_index, int velocity_index,
                         int solver_body, const btVector3& linear, const btVector3& relpos_cross);
  // Applies a row's impulse to one of its sides: a multibody's solver velocity change and its
  // pending one (over its moving dofs), or a solver body's, as Bullet does.
  void apply_side_impulse(btMultiBody* multibody, int jacobian_index, int velocity_index,
                          int solver_body, const btVector3& linear,
                          const btVector3& angular_component, double impulse);
  // The multibody's pending velocity change, which Bullet's applyDeltaVeeMultiDof2 adds to and
  // the world adds to its velocities after the solve (Bullet gives it out read-only).
  static btScalar* pending_velocity_change(btMultiBody& multibody) {
    return const_cast<btScalar*>(multibody.getDeltaVelocityVector());
  }

  std::unordered_map<const btCollisionObject*, ContactBody> contact_bodies_;
  std::vector<MujocoJointInertia*> joint_inertias_;
  // set_free_body_damping's bodies and their damping.
  std::vector<std::pair<const btRigidBody*, double>> damped_bodies_;
  std::vector<btScalar> scratch_delta_;               // a row side's M^-1 J^T before its correction
  std::vector<Eigen::Vector3d> scratch_vertices_;     // a hull's vertices (plane-mesh contacts)
  std::vector<PlaneMeshPoint> scratch_plane_points_;  // and its plane-mesh points
  // Start-of-substep joint velocities per multibody (6 base + dofs).
  std::unordered_map<const btMultiBody*, std::vector<double>> start_velocities_;
  std::vector<btPersistentManifold*> bullet_manifolds_;  // scratch: the manifolds Bullet solves
  std::vector<btPersistentManifold*> mujoco_manifolds_;  // scratch: ours
  bool bullet_sweep_ = false;                            // use_bullet_sweep
  bool newton_solver_ = false;                           // set_newton_solver
  long newton_substeps_ = 0;
  long newton_iterations_ = 0;
  PrimalNewtonSolver newton_;
  // The Newton problem's dofs: a multibody's moving dofs or a rigid body's six, from an offset.
  struct NewtonBody {
    btMultiBody* multibody = nullptr;
    int solver_body = -1;
    int offset = 0;
  };
  std::vector<NewtonBody> newton_bodies_;
  Eigen::VectorXd newton_start_;  // the velocity change at the start (warm start)
  Eigen::VectorXd newton_x_;      // and the solve's
  std::vector<btMultiBodySolverConstraint*> newton_rows_;  // the rows posed (not disabled)
  int bullet_normal_row_count_ = 0;      // Bullet's contact rows, before ours in the same array
  std::vector<ContactRecord> contacts_;  // this substep's
  std::vector<ContactRecord> previous_contacts_;  // the last finished substep's
  std::vector<double> previous_impulses_;         // their rows' impulses
};

}  // namespace nsr::sim
