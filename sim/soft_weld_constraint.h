#pragma once
// The benchmark's mocap weld: a soft 6-DoF constraint pulling one robot frame onto a target
// pose in world, with MuJoCo's solref/solimp dynamics (critically damped, time constant 0.02 s).

#include <Eigen/Geometry>
#include <array>

#include "sim/physics_world.h"
#include "sim/robot_row_constraint.h"
#include "sim/soft_constraint.h"

namespace nsr::sim {

class RobotModel;

// How the weld's rows are made.
struct SoftWeldOptions {
  // false: rows 3-5 hold the rotation vector taking the target's orientation to F's, in world
  // axes, with the rotational invweight0. true: MuJoCo 2.2.2's: r = imag(conj(q_F) q_T) in F's
  // axes with its half-rate Jacobian, and (as 2.2.2's mj_diagApprox does) the translational
  // invweight0 for all six rows.
  bool mujoco_orientation_rows = false;
  // > 0: the translational invweight0 instead of the one computed at the first substep (MuJoCo's
  // body_invweight0 includes the mobility of dofs this model does not have, such as the base's).
  double translation_inverse_weight = 0.0;
};

// Weld of frame F of a robot to the target pose X_WT; the target can move every step.
//
// As in MuJoCo, each row's regulariser is R = (1 - d) / d * w, with w the body's mean inverse
// weight (translational for rows 0-2, rotational for rows 3-5) taken once, in the configuration
// of the first substep (MuJoCo: body_invweight0 at qpos0), not the current A_ii. This matters
// at the edge of the workspace, where the current A_ii would let the arm stretch 2 cm further
// than MuJoCo's (x = 1.56 instead of 1.54 for a full +x action).
class SoftWeldConstraint : public RobotRowConstraint, public PhysicsWorld::SubstepListener {
 public:
  // `robot` and its world must outlive the constraint, which registers itself with the world.
  SoftWeldConstraint(RobotModel& robot, int frame, const SoftConstraintParameters& parameters,
                     const SoftWeldOptions& options = {});
  ~SoftWeldConstraint() override;

  // Where the weld pulls frame F to.
  void set_target(const Eigen::Isometry3d& X_WT) { X_WT_ = X_WT; }
  const Eigen::Isometry3d& target() const { return X_WT_; }
  const SoftConstraintParameters& parameters() const { return parameters_; }

  // ------------------------------------------------------------------ SubstepListener
  // Computes the rows' Jacobians, violations and target velocities for the coming substep.
  void before_substep(double dt_s) override;

  // ------------------------------------------------------------------ btMultiBodyConstraint
  void finalizeMultiDof() override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  RobotModel& robot_;
  int frame_;
  SoftConstraintParameters parameters_;
  // Which inverse weight row `row` takes (0 translation, 1 rotation).
  int row_weight(int row) const;

  SoftWeldOptions options_;
  Eigen::Isometry3d X_WT_ = Eigen::Isometry3d::Identity();
  std::array<double, 6> target_velocity_{};      // per row: J v + dt a_ref
  std::array<double, 6> solver_row_velocity_{};  // per row: J v seen by the solver
  double impedance_ = 0.0;                       // d of the whole violation, for every row
  std::array<double, 2> inverse_weight_{};       // MuJoCo's invweight0 (translation, rotation)
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
};

}  // namespace nsr::sim
