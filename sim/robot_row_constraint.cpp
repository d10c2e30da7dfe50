#include "sim/robot_row_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "sim/mujoco_contact_solver.h"
#include "sim/mujoco_joint_inertia.h"
#include "sim/physics_world.h"

namespace nsr::sim {

void RobotRowConstraint::begin_rows() {
  joint_inertia_ = world_.contact_solver().active_joint_inertia(m_bodyA);
}

double RobotRowConstraint::fill_robot_row(btMultiBodySolverConstraint& row,
                                          btMultiBodyJacobianData& data, const btScalar* jacobian,
                                          double lower, double upper) {
  btMultiBody& body = *m_bodyA;
  const int ndof = body.getNumDofs() + 6;
  // Body A only: B is the same robot with a zero Jacobian, which the solver then skips (the
  // constraint keeps m_bodyB for the island; a row without a body B acts on nothing there).
  row.m_multiBodyA = m_bodyA;
  row.m_multiBodyB = nullptr;
  row.m_solverBodyIdB = -1;
  row.m_linkA = m_linkA;
  row.m_linkB = m_linkB;
  // The robot's slot in the solver's velocity array.
  int velocity_index = body.getCompanionId();
  if (velocity_index < 0) {
    velocity_index = data.m_deltaVelocities.size();
    body.setCompanionId(velocity_index);
    data.m_deltaVelocities.resize(velocity_index + ndof);
  }
  row.m_deltaVelAindex = velocity_index;
  row.m_deltaVelBindex = -1;

  // The Jacobian and M^-1 J^T (the solve's).
  row.m_jacAindex = data.m_jacobians.size();
  data.m_jacobians.resize(row.m_jacAindex + ndof);
  data.m_deltaVelocitiesUnitImpulse.resize(row.m_jacAindex + ndof);
  row.m_jacBindex = -1;
  btScalar* jacobian_a = &data.m_jacobians[row.m_jacAindex];
  btScalar* delta_a = &data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
  for (int i = 0; i < ndof; ++i) jacobian_a[i] = jacobian[i];
  MujocoJointInertia::row_response(body, joint_inertia_, jacobian_a, delta_a, data.scratch_r,
                                   data.scratch_v);
  const btVector3 zero(0, 0, 0);
  row.m_relpos1CrossNormal = zero;
  row.m_contactNormal1 = zero;
  row.m_relpos2CrossNormal = zero;
  row.m_contactNormal2 = zero;
  row.m_angularComponentA = zero;
  row.m_angularComponentB = zero;

  // 1 / A, the velocity and the rest of Bullet's fields (the soft rows then pose their own).
  double inverse_mass = 0.0, velocity = 0.0;
  const btScalar* qdot = body.getVelocityVector();
  for (int i = 0; i < ndof; ++i) {
    inverse_mass += jacobian_a[i] * delta_a[i];
    velocity += jacobian_a[i] * qdot[i];
  }
  row.m_jacDiagABInv = inverse_mass > SIMD_EPSILON ? 1.0 / inverse_mass : 0.0;
  row.m_friction = 0;
  row.m_appliedImpulse = 0;
  row.m_appliedPushImpulse = 0;
  row.m_rhs = -velocity * row.m_jacDiagABInv;
  row.m_rhsPenetration = 0;
  row.m_cfm = 0;
  row.m_lowerLimit = lower;
  row.m_upperLimit = upper;
  return velocity;
}

}  // namespace nsr::sim
