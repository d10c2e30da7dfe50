#include "sim/joint_limit_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

namespace nsr::sim {

JointLimitConstraint::JointLimitConstraint(RobotModel& robot, int link, int velocity_index,
                                           double lower, double upper)
    // Two rows: the lower limit's, then the upper's (Bullet's order).
    : RobotRowConstraint(robot, link, 2, MULTIBODY_CONSTRAINT_LIMIT),
      velocity_index_(velocity_index),
      lower_(lower),
      upper_(upper) {
  finalizeMultiDof();
}

void JointLimitConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  jacobianA(0)[velocity_index_] = 1;
  jacobianA(1)[velocity_index_] = -1;
  m_numDofsFinalized = m_jacSizeBoth;
}

void JointLimitConstraint::createConstraintRows(btMultiBodyConstraintArray& rows,
                                                btMultiBodyJacobianData& data,
                                                const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  begin_rows();
  const btScalar q = m_bodyA->getJointPos(m_linkA);
  for (int row = 0; row < 2; ++row) {
    const btScalar penetration = row == 0 ? q - lower_ : upper_ - q;
    if (penetration > 0) continue;
    btMultiBodySolverConstraint& solver_row = rows.expandNonInitializing();
    const double velocity =
        fill_robot_row(solver_row, data, jacobianA(row), 0.0, m_maxAppliedImpulse);
    solver_row.m_orgConstraint = this;
    solver_row.m_orgDofIndex = row;
    // Bullet's right-hand side, operation for operation.
    const btScalar positional_error = -penetration * info.m_erp / info.m_timeStep;
    const btScalar velocity_error = -velocity;
    const btScalar penetration_impulse = positional_error * solver_row.m_jacDiagABInv;
    const btScalar velocity_impulse = velocity_error * solver_row.m_jacDiagABInv;
    solver_row.m_rhs = penetration_impulse + velocity_impulse;
    solver_row.m_rhsPenetration = 0;
  }
}

}  // namespace nsr::sim
