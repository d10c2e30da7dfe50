// MujocoContactSolver's sweep over the rows and its rows' impulses (the rest of the class is in
// mujoco_contact_solver.cpp and mujoco_contact_solver_newton.cpp). In a file of its own because
// it is compiled, like Bullet, without contracted multiply-adds (-ffp-contract=off,
// sim/CMakeLists.txt): its arithmetic is Bullet's resolveSingleConstraintRowGeneric's operation
// for operation, so the sweep is Bullet's bit for bit.

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "sim/mujoco_contact_solver.h"

namespace nsr::sim {

btScalar MujocoContactSolver::side_velocity(const btMultiBody* multibody, int jacobian_index,
                                            int velocity_index, int solver_body,
                                            const btVector3& linear,
                                            const btVector3& relpos_cross) {
  if (multibody != nullptr) {
    // A fixed base's six velocity entries are 0: its terms add nothing (the sum is the same bit
    // for bit).
    const btScalar* jacobian = &m_data.m_jacobians[jacobian_index];
    const btScalar* dv = &m_data.m_deltaVelocities[velocity_index];
    btScalar velocity = 0;
    for (int i = multibody->hasFixedBase() ? 6 : 0; i < multibody->getNumDofs() + 6; ++i)
      velocity += jacobian[i] * dv[i];
    return velocity;
  }
  if (solver_body < 0) return 0;
  const btSolverBody& body = m_tmpSolverBodyPool[solver_body];
  return linear.dot(body.m_deltaLinearVelocity) + relpos_cross.dot(body.m_deltaAngularVelocity);
}

void MujocoContactSolver::apply_side_impulse(btMultiBody* multibody, int jacobian_index,
                                             int velocity_index, int solver_body,
                                             const btVector3& linear,
                                             const btVector3& angular_component, double impulse) {
  if (multibody != nullptr) {
    // Bullet's applyDeltaVee and applyDeltaVeeMultiDof2 in one loop (DIRECTLY_UPDATE_VELOCITY_
    // DURING_SOLVER_ITERATIONS), without a fixed base's six entries (their unit responses are 0).
    const btScalar* response = &m_data.m_deltaVelocitiesUnitImpulse[jacobian_index];
    btScalar* dv = &m_data.m_deltaVelocities[velocity_index];
    btScalar* pending = pending_velocity_change(*multibody);
    for (int i = multibody->hasFixedBase() ? 6 : 0; i < multibody->getNumDofs() + 6; ++i) {
      dv[i] += response[i] * impulse;
      pending[i] += response[i] * impulse;
    }
  } else if (solver_body >= 0) {
    btSolverBody& body = m_tmpSolverBodyPool[solver_body];
    body.internalApplyImpulse(linear * body.internalGetInvMass(), angular_component, impulse);
  }
}

btScalar MujocoContactSolver::resolve_row(btMultiBodySolverConstraint& c) {
  btScalar delta_impulse = c.m_rhs - btScalar(c.m_appliedImpulse) * c.m_cfm;
  const btScalar velocity_a =
      side_velocity(c.m_multiBodyA, c.m_jacAindex, c.m_deltaVelAindex, c.m_solverBodyIdA,
                    c.m_contactNormal1, c.m_relpos1CrossNormal);
  const btScalar velocity_b =
      side_velocity(c.m_multiBodyB, c.m_jacBindex, c.m_deltaVelBindex, c.m_solverBodyIdB,
                    c.m_contactNormal2, c.m_relpos2CrossNormal);
  delta_impulse -= velocity_a * c.m_jacDiagABInv;
  delta_impulse -= velocity_b * c.m_jacDiagABInv;
  const btScalar sum = btScalar(c.m_appliedImpulse) + delta_impulse;
  if (sum < c.m_lowerLimit) {
    delta_impulse = c.m_lowerLimit - c.m_appliedImpulse;
    c.m_appliedImpulse = c.m_lowerLimit;
  } else if (sum > c.m_upperLimit) {
    delta_impulse = c.m_upperLimit - c.m_appliedImpulse;
    c.m_appliedImpulse = c.m_upperLimit;
  } else {
    c.m_appliedImpulse = sum;
  }
  apply_side_impulse(c.m_multiBodyA, c.m_jacAindex, c.m_deltaVelAindex, c.m_solverBodyIdA,
                     c.m_contactNormal1, c.m_angularComponentA, delta_impulse);
  apply_side_impulse(c.m_multiBodyB, c.m_jacBindex, c.m_deltaVelBindex, c.m_solverBodyIdB,
                     c.m_contactNormal2, c.m_angularComponentB, delta_impulse);
  return delta_impulse / c.m_jacDiagABInv;
}

btScalar MujocoContactSolver::solveSingleIteration(
    int iteration, btCollisionObject** bodies, int numBodies, btPersistentManifold** manifoldPtr,
    int numManifolds, btTypedConstraint** constraints, int numConstraints,
    const btContactSolverInfo& infoGlobal, btIDebugDraw* debugDrawer) {
  // Bullet's own contacts' friction rows (none where every contact is MuJoCo's): Bullet's sweep.
  if (bullet_sweep_ || m_multiBodyFrictionContactConstraints.size() > 0 ||
      m_multiBodySpinningFrictionContactConstraints.size() > 0 ||
      m_multiBodyTorsionalFrictionContactConstraints.size() > 0)
    return btMultiBodyConstraintSolver::solveSingleIteration(
        iteration, bodies, numBodies, manifoldPtr, numManifolds, constraints, numConstraints,
        infoGlobal, debugDrawer);
  // Bullet's rigid-body rows, then (btMultiBodyConstraintSolver::solveSingleIteration's order)
  // the multibody constraints' rows, back and forth, then the contact rows.
  btScalar residual = btSequentialImpulseConstraintSolver::solveSingleIteration(
      iteration, bodies, numBodies, manifoldPtr, numManifolds, constraints, numConstraints,
      infoGlobal, debugDrawer);
  const auto touched = [](const btMultiBodySolverConstraint& row) {
    if (row.m_multiBodyA) row.m_multiBodyA->setPosUpdated(false);
    if (row.m_multiBodyB) row.m_multiBodyB->setPosUpdated(false);
  };
  btScalar non_contact_residual = 0;
  const int non_contact_rows = m_multiBodyNonContactConstraints.size();
  for (int inner = 0; inner < infoGlobal.m_numNonContactInnerIterations; ++inner) {
    non_contact_residual = 0;
    for (int j = 0; j < non_contact_rows; ++j) {
      btMultiBodySolverConstraint& row =
          m_multiBodyNonContactConstraints[iteration & 1 ? j : non_contact_rows - 1 - j];
      const btScalar r = resolve_row(row);
      non_contact_residual = btMax(non_contact_residual, r * r);
      touched(row);
    }
  }
  residual = btMax(residual, non_contact_residual);
  for (int j = 0; j < m_multiBodyNormalContactConstraints.size(); ++j) {
    btMultiBodySolverConstraint& row = m_multiBodyNormalContactConstraints[j];
    btScalar r = 0;
    if (iteration < infoGlobal.m_numIterations) r = resolve_row(row);
    residual = btMax(residual, r * r);
    touched(row);
  }
  return residual;
}

}  // namespace nsr::sim
