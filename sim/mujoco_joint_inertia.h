#pragma once

// MuJoCo's armature and implicit joint damping for a Bullet multibody, by the dense joint-space
// inertia.
//
// MuJoCo adds a joint's armature to the diagonal of the joint-space inertia only: M + A, with A
// diagonal. Bullet's articulated-body algorithm has no such term (an inertia added to the child
// body about the joint axis would also load every parent joint with a parallel axis, and couple
// them). MuJoCo's Euler integrator also takes the joint damping D implicitly: the solver finds the
// constraint forces with M + A, and the velocity is then advanced with (M + A + h D)^-1.
//
// As MuJoCo does, this class forms M once per substep (the composite-rigid-body algorithm, in the
// world frame about the base's origin) and factors M + A and M + A + h D (Cholesky; a robot's
// 15 dofs make both a few microseconds). The solver (sim/mujoco_contact_solver)
//   - at the start of its setup, replaces Bullet's free velocity change dv = h M^-1 f by
//     (M + A)^-1 M dv = h (M + A)^-1 f;
//   - takes each row's (M + A)^-1 J^T from the factor (row_response), and its Jacobian from the
//     same kinematics (point_jacobian), instead of Bullet's articulated-body passes;
//   - at its finish, replaces the substep's velocity change dv by (M + A + h D)^-1 (M + A) dv.
// Only a fixed-base multibody (the Fetch stands on its base's slides) is supported.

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

  // The joints of `multibody` (not owned; fixed base) with an armature or a damping to take
  // implicitly (armature >= 0: a joint without one, as MuJoCo's base slides, is only damped),
  // stepped with dt.
  MujocoJointInertia(btMultiBody& multibody, std::vector<Joint> joints, double timestep_s);

  // The multibody it corrects.
  const btMultiBody& multibody() const { return multibody_; }
  btMultiBody& multibody() { return multibody_; }

  // ------------------------------------------------------------------ one substep's solve
  // At the start of the solver's setup (Bullet's free velocities computed, no rows yet): M and the
  // factors at the current configuration, and the free velocity change v - v_start replaced
  // by its (M + A)^-1 version. v_start: the velocities at the start of the substep (6 + dofs).
  void begin_solve(const std::vector<double>& v_start);
  // Whether begin_solve ran for this substep and end_solve has not (the factors are valid).
  bool active() const { return active_; }
  // The links' world poses, centres of mass and joint motions at the multibody's present
  // configuration, for point_jacobian. begin_solve uses them as they are when they were updated
  // since the last end_solve (the configuration moves only after a solve), else updates them.
  void update_kinematics();
  // Writes (M + A)^-1 J^T (6 + dofs; the fixed base's six entries 0) for a row J (6 + dofs).
  void solve(const btScalar* jacobian, btScalar* delta) const;
  // Writes the Jacobian (6 + dofs; the base's six entries 0) of a row on link `link` (-1: the
  // base) at the point p_WC: (linear . v_C + angular . omega) per unit joint velocity, as Bullet's
  // fillConstraintJacobianMultiDof computes it (from the last update_kinematics).
  void point_jacobian(int link, const btVector3& p_WC, const btVector3& angular_W,
                      const btVector3& linear_W, btScalar* jacobian) const;
  // A solver row's M^-1 J^T (6 + dofs) for `multibody`: Bullet's, or MuJoCo's (M + A)^-1 J^T
  // through `inertia` when it is not nullptr. The scratch arrays are Bullet's solver's.
  static void row_response(btMultiBody& multibody, const MujocoJointInertia* inertia,
                           const btScalar* jacobian, btScalar* delta,
                           btAlignedObjectArray<btScalar>& scratch_r,
                           btAlignedObjectArray<btVector3>& scratch_v);
  // At the solver's finish (before Bullet adds the solver's velocity change): the substep's
  // velocity change through MuJoCo's implicit damping.
  void end_solve(const std::vector<double>& v_start);

  // ------------------------------------------------------------------ the free motion
  // Instead of Bullet's articulated-body pass (sim/multibody_world), at the start of a substep:
  // M and the factors at the present configuration, and the velocities advanced by MuJoCo's free
  // acceleration, v += dt (M + A)^-1 (tau - c(q, v)) (tau: the joint torques and link forces
  // applied to the multibody, gravity among them: Bullet applies it as link forces before the
  // pass; c: the velocity terms). begin_solve then takes the velocities as they are. The applied
  // forces stay (Bullet clears them at the end of the step).
  void step_free_motion(double dt_s);
  // tau - c(q, v) (dofs entries): the joint torques and the links' applied forces less the bias
  // of the recursive Newton-Euler algorithm with zero joint accelerations (from the kinematics of
  // the last update_kinematics and the present velocities).
  void free_force(Eigen::VectorXd& force);

  // ------------------------------------------------------------------ the inertia
  // The joint-space inertia M (dofs square, without the armature) of the last begin_solve.
  const Eigen::MatrixXd& mass_matrix() const { return mass_; }
  // The armature A per dof (the diagonal MuJoCo adds to M).
  const Eigen::VectorXd& armature() const { return armature_; }

 private:
  // M (the composite-rigid-body algorithm) from the kinematics of update_kinematics.
  void compute_mass_matrix();
  // M, the factors of M + A and M + A + h D and the inverse of M + A at the present
  // configuration (once per substep).
  void prepare_factors();

  btMultiBody& multibody_;
  int dofs_;  // the multibody's dofs (the velocity vector has 6 more, the fixed base's)
  bool active_ = false;
  bool kinematics_current_ = false;   // update_kinematics ran since the last end_solve
  bool factors_current_ = false;      // prepare_factors ran since the last end_solve
  bool free_motion_stepped_ = false;  // step_free_motion ran since the last end_solve

  // Per dof: the armature and h D.
  Eigen::VectorXd armature_;
  Eigen::VectorXd damping_;

  // Kinematics per link (world frame; points relative to the base's origin p_WB).
  std::vector<Eigen::Matrix3d> R_WL_;    // the link frame's orientation
  std::vector<Eigen::Vector3d> p_BL_;    // the link's centre of mass
  std::vector<Eigen::Vector3d> axis_w_;  // its joint's motion per unit velocity: omega
  std::vector<Eigen::Vector3d> axis_v_;  // and the velocity of the point at the base's origin
  std::vector<int> dof_of_link_;         // the link's dof (-1: a fixed joint)
  // The composite bodies (each link's subtree) about the base's origin: mass, first moment
  // m p and rotational inertia.
  std::vector<double> composite_mass_;
  std::vector<Eigen::Vector3d> composite_moment_;
  std::vector<Eigen::Matrix3d> composite_inertia_;
  // Each link's own first moment m p and rotational inertia about the base's origin.
  std::vector<Eigen::Vector3d> link_moment_;
  std::vector<Eigen::Matrix3d> link_inertia_;
  // The recursive Newton-Euler pass per link (world frame, about the base's origin): spatial
  // velocity (angular, linear), spatial acceleration, and the force (moment, force) its subtree
  // takes from its parent.
  std::vector<Eigen::Vector3d> velocity_w_, velocity_v_;
  std::vector<Eigen::Vector3d> acceleration_w_, acceleration_v_;
  std::vector<Eigen::Vector3d> force_moment_, force_linear_;

  // A Cholesky factor L (L L^T = the matrix; row-major lower triangle, dofs square), written by
  // factor() and used by solve_in_place(): plain loops, as Eigen's dynamic-size triangular
  // solves cost several times the arithmetic of a 15-dof robot.
  struct Cholesky {
    std::vector<double> lower;
    std::vector<double> inverse_diagonal;  // 1 / L_ii
  };
  // Factors the symmetric positive definite `matrix` into `cholesky`.
  void factor(const Eigen::MatrixXd& matrix, Cholesky& cholesky) const;
  // inverse_ <- (L L^T)^-1.
  void invert(const Cholesky& cholesky);
  // x <- (L L^T)^-1 x for x of dofs entries.
  void solve_in_place(const Cholesky& cholesky, double* x) const;

  Eigen::MatrixXd mass_;            // M (dofs square)
  Eigen::MatrixXd scratch_matrix_;  // M + A, then M + A + h D
  Cholesky factor_;                 // of M + A
  // (M + A)^-1 (dofs square, column-major): a row's (M + A)^-1 J^T is the sum of its columns
  // over the row's nonzero entries (a joint limit's one, a base contact's three), without the
  // sequential triangular solves.
  Eigen::MatrixXd inverse_;
  std::vector<double> scratch_lower_inverse_;  // L^-1 (row-major, dofs square)
  Cholesky damped_;                            // of M + A + h D
  Eigen::VectorXd scratch_dv_;                 // dofs
  Eigen::VectorXd scratch_rhs_;                // dofs
  Eigen::VectorXd applied_;                    // a velocity change (6 + dofs)
  Eigen::VectorXd free_force_;                 // tau - c (dofs)
};

}  // namespace nsr::sim
