#pragma once
// MuJoCo's contact of a cylinder (the Slide puck) with a box (the table): one soft contact point
// found by libccd's MPR with MuJoCo's support functions, with a pyramidal friction cone.
//
// MuJoCo 2.2 collides a cylinder with a box as two general convex shapes (libccd's MPR), which
// gives one contact per pair, not a contact patch. A puck lying flat on the table therefore
// rests on a single point that jumps from one side of its rim to the other as it rocks, and its
// soft contact carries the 2 kg only about 6 mm deep: MuJoCo's puck settles at z 0.41402, not
// at 0.42 (fetch-tasks.md 5.3). Bullet's cylinder-box contact manifold holds the puck flat on its
// geometry instead. SinglePointContact replaces it (the pair's Bullet collision is switched off)
// with MuJoCo's single point and MuJoCo's soft-contact dynamics, so the puck sinks and rocks as
// MuJoCo's does (docs/physics.md).

#include <Eigen/Core>

#include "sim/physics_world.h"
#include "sim/soft_constraint.h"

class btRigidBody;

namespace nsr::sim {

// The two shapes: a cylinder along its local z (centred on its body's centre of mass) and a box
// (centred on its static body's origin).
struct SinglePointContactGeometry {
  double cylinder_radius_m = 0.025;
  double cylinder_half_height_m = 0.02;
  Eigen::Vector3d box_half_extents_m{0.625, 0.45, 0.2};
};

// The contact's MuJoCo parameters: the pair's friction (the max of the two geoms') and its
// solref/solimp (MuJoCo's defaults).
struct SinglePointContactParameters {
  double friction = 0.1;
  SoftConstraintParameters soft;
  // The cylinder's free-joint damping (MuJoCo's joint damping, N s/m and N m s/rad), which
  // MuJoCo's implicit Euler step applies together with the contact impulse: the impulse moves the
  // cylinder through M + dt D instead of M. The damping of the velocity itself is left to
  // FreeBodyDamping.
  double cylinder_damping = 0.0;
};

// The single soft contact between a free cylinder and a static box.
//
// Before each substep it runs libccd's MPR penetration (MuJoCo's mjc_Convex: geom centres as
// interior points, MuJoCo's box and cylinder support functions, tolerance 1e-6, 50 iterations),
// which gives the depth, the normal n (into the cylinder) and the contact point. With MuJoCo's
// contact frame (t1, t2) and the four pyramid edges n +- mu t1, n +- mu t2, MuJoCo's
// soft-constraint problem of one step is solved exactly for the edge impulses f:
//   (A + R) f = v_target - J v_free,  f >= 0, complementary,
// - A = J M^-1 J^T; v_free = the velocities after gravity alone;
// - v_target = J v + dt a_ref,  a_ref = -b J v - k d r  (r = signed distance, d = MuJoCo's
//   impedance of |r|);
// - R = 2 mu^2 (1 - d)/d w (1 + mu^2),  w = 1/m  (MuJoCo's pyramidal regulariser with the
//   body's invweight0).
// The impulse is applied to the cylinder (through M + dt D, as MuJoCo's implicit damping does)
// before Bullet's solver runs, so the other contacts (fingers, floor) see it; it does not respond
// to them within the same substep (one substep of lag, 2 ms).
class SinglePointContact : public PhysicsWorld::SubstepListener {
 public:
  // `cylinder` and `box` (static) must belong to `world` and outlive the contact, which keeps the
  // pair's own Bullet collision off and listens to the world's substeps until destroyed.
  SinglePointContact(PhysicsWorld& world, btRigidBody& cylinder, btRigidBody& box,
                     const SinglePointContactGeometry& geometry,
                     const SinglePointContactParameters& parameters = {});
  ~SinglePointContact() override;
  SinglePointContact(const SinglePointContact&) = delete;
  SinglePointContact& operator=(const SinglePointContact&) = delete;

  // ------------------------------------------------------------------ the last substep's contact
  // Whether the last substep had a contact.
  bool active() const { return active_; }
  // The contact's signed distance (m, negative: penetrating).
  double distance_m() const { return distance_m_; }
  // The contact point in world (MPR's, midway between the two surfaces).
  const Eigen::Vector3d& p_WC() const { return p_WC_; }
  // The contact normal in world, pointing from the box into the cylinder.
  const Eigen::Vector3d& normal_W() const { return normal_W_; }

  // ------------------------------------------------------------------ SubstepListener
  // Finds the contact, solves it and applies its impulse.
  void before_substep(double dt_s) override;

 private:
  static constexpr int kEdges = 4;  // condim 3: two pairs of pyramid edges

  PhysicsWorld& world_;
  btRigidBody& cylinder_;
  btRigidBody& box_;
  SinglePointContactGeometry geometry_;
  SinglePointContactParameters parameters_;

  bool active_ = false;
  double distance_m_ = 0.0;
  Eigen::Vector3d p_WC_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W_ = Eigen::Vector3d::UnitZ();
};

// The unique solution f of the linear complementarity problem  M f - c = w,  f >= 0, w >= 0,
// f^T w = 0  for a symmetric positive definite 4 x 4 M, by trying every set of active rows.
Eigen::Vector4d solve_small_lcp(const Eigen::Matrix4d& M, const Eigen::Vector4d& c);

}  // namespace nsr::sim
