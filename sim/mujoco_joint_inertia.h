#pragma once

// MuJoCo's armature and implicit joint damping for a Bullet multibody.
//
// MuJoCo adds a joint's armature to the diagonal of the joint-space inertia only: M + A, with A
// diagonal. Bullet's articulated-body algorithm has no such term (an inertia added to the child
// body about the joint axis would also load every parent joint with a parallel axis, and couple
// them). MuJoCo's Euler integrator also takes the joint damping D implicitly: the solver finds the
// constraint forces with M + A, and the velocity is then advanced with (M + A + h D)^-1.
//
// This class gives Bullet's solve both, exactly, through low-rank corrections of Bullet's M^-1
// (Woodbury's identity over the k joints that carry an armature, E the k columns of the identity):
//   (M + E A E^T)^-1 x = P x,  P = I - G K E^T,  G = M^-1 E,  K = (I + A E^T G)^-1 A
// (= (A^-1 + E^T G)^-1, and defined for a zero armature);
// each substep G costs k of Bullet's M^-1 products. The solver (sim/mujoco_contact_solver)
//   - at the start of its setup, replaces the free velocity change h M^-1 f by P of it;
//   - replaces each row's M^-1 J^T by P of it (and the row's A_ii and terms with it);
//   - at its finish, replaces the substep's velocity change dv by (M + A + h D)^-1 (M + A) dv
//     = dv - H (I + B S)^-1 B E^T dv,  H = P G,  S = E^T H,  B = h D.

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Dense>
#include <vector>

namespace nsr::sim {

class MujocoJointInertia {
 public:
  // One joint with an armature: its index into the multibody's velocity vector (6 + dof offset),
  // its armature (kg m^2 or kg) and its damping (N m s/rad or N s/m; also applied explicitly).
  struct Joint {
    int velocity_index = -1;
    double armature = 0.0;
    double damping = 0.0;
  };

  // The joints of `multibody` (not owned) with an armature or a damping to take implicitly
  // (armature >= 0: a joint without one, as MuJoCo's base slides, is only damped), stepped
  // with dt.
  MujocoJointInertia(btMultiBody& multibody, std::vector<Joint> joints, double timestep_s);

  // The multibody it corrects.
  const btMultiBody& multibody() const { return multibody_; }

  // ------------------------------------------------------------------ one substep's solve
  // At the start of the solver's setup (Bullet's free velocities computed, no rows yet): the
  // corrections at the current configuration, and the free velocity change v - v_start replaced
  // by its (M + A)^-1 version. v_start: the velocities at the start of the substep (6 + dofs).
  void begin_solve(const std::vector<double>& v_start);
  // Whether begin_solve ran for this substep and end_solve has not (the corrections are valid).
  bool active() const { return active_; }
  // Replaces an M^-1 J^T column (6 + dofs) by (M + A)^-1 J^T, in place.
  void correct(btScalar* delta) const;
  // Writes (M + A)^-1 J^T (6 + dofs) for a row J (6 + dofs) that is zero off this class's
  // joints, as H E^T J^T, without an M^-1 product (a joint limit's row, or a contact on a body
  // that only these joints move, as the base on its slides); returns false, writing nothing,
  // for any other row.
  bool solve_on_joints(const btScalar* jacobian, btScalar* delta) const;
  // A solver row's M^-1 J^T (6 + dofs) for `multibody`: Bullet's, or through `inertia` (MuJoCo's
  // (M + A)^-1 J^T, directly for a row on its joints) when it is not nullptr. The scratch arrays
  // are Bullet's solver's.
  static void row_response(btMultiBody& multibody, const MujocoJointInertia* inertia,
                           const btScalar* jacobian, btScalar* delta,
                           btAlignedObjectArray<btScalar>& scratch_r,
                           btAlignedObjectArray<btVector3>& scratch_v);
  // At the solver's finish (before Bullet adds the solver's velocity change): the substep's
  // velocity change through MuJoCo's implicit damping.
  void end_solve(const std::vector<double>& v_start);

 private:
  btMultiBody& multibody_;
  std::vector<Joint> joints_;
  std::vector<char> is_joint_;  // per velocity index (6 + dofs): one of joints_
  double timestep_s_;
  int size_;  // 6 + dofs
  bool active_ = false;

  Eigen::MatrixXd G_;                        // M^-1 E (size x k)
  Eigen::MatrixXd GK_;                       // G K (size x k)
  Eigen::MatrixXd H_;                        // (M + A)^-1 E (size x k)
  Eigen::MatrixXd damping_gain_;             // (I + B S)^-1 B (k x k)
  Eigen::MatrixXd EtG_;                      // E^T G (k x k)
  Eigen::MatrixXd K_;                        // K (k x k)
  Eigen::VectorXd damping_;                  // h D per joint
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;  // k x k
  Eigen::MatrixXd scratch_kk_;               // k x k
  Eigen::VectorXd scratch_k_;                // k
  mutable Eigen::VectorXd correct_scratch_;  // k, for correct() and end_solve()
  Eigen::VectorXd scratch_n_;                // size
  std::vector<btScalar> unit_force_;         // scratch for Bullet's M^-1 products
  std::vector<btScalar> mobility_;           // scratch
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
};

}  // namespace nsr::sim
