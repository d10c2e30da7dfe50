#pragma once
// A joint's hard limits, as Bullet's btMultiBodyJointLimitConstraint makes them, but filled as the
// robot's own rows (sim/robot_row_constraint): with MuJoCo's joint-space inertia where it is
// active, and never reading Bullet's articulated-body pass (so that sim/multibody_world may skip
// that pass for the robot).
//
// Per side, a row exists while the joint is at or past the limit (penetration p = q - lower, or
// upper - q, <= 0): J = +1 (lower) or -1 (upper) on the joint's velocity, impulse in
// [0, m_maxAppliedImpulse], cfm 0, and rhs = (-p erp / dt - J v) / A, Bullet's Baumgarte
// correction without split impulse. With Bullet's M^-1 (no joint inertia active) the rows are
// Bullet's bit for bit.

#include "sim/robot_row_constraint.h"

namespace nsr::sim {

class JointLimitConstraint : public RobotRowConstraint {
 public:
  // Limits the joint of Bullet link `link` of `robot` (velocity index `velocity_index`) to
  // [lower, upper] (rad or m).
  JointLimitConstraint(RobotModel& robot, int link, int velocity_index, double lower, double upper);

  // ------------------------------------------------------------------ btMultiBodyConstraint
  void finalizeMultiDof() override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  int velocity_index_;
  double lower_;
  double upper_;
};

}  // namespace nsr::sim
