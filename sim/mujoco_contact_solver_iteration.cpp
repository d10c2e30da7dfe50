// MujocoContactSolver's sweep over the rows (the rest of the class is in
// mujoco_contact_solver.cpp). In a file of its own because it is compiled, like Bullet, without
// contracted multiply-adds
// (-ffp-contract=off, sim/CMakeLists.txt): its arithmetic is Bullet's
// resolveSingleConstraintRowGeneric's operation for operation, so the solve is Bullet's bit for
// bit.

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <algorithm>

#include "sim/mujoco_contact_solver.h"

namespace nsr::sim {
namespace {

// The multibody's pending velocity change, which applyDeltaVeeMultiDof2 adds to (and the world
// adds to its velocities after the solve). Bullet gives it out read-only; the multibody itself
// is not const.
btScalar* pending_velocity_change(btMultiBody& multibody) {
  return const_cast<btScalar*>(multibody.getDeltaVelocityVector());
}

}  // namespace

btScalar MujocoContactSolver::resolve_row(btMultiBodySolverConstraint& c) {
  btScalar* jacobians = &m_data.m_jacobians[0];
  btScalar* delta_velocities = &m_data.m_deltaVelocities[0];
  btScalar* unit_responses = &m_data.m_deltaVelocitiesUnitImpulse[0];
  btScalar delta_impulse = c.m_rhs - btScalar(c.m_appliedImpulse) * c.m_cfm;
  btScalar velocity_a = 0;
  btScalar velocity_b = 0;
  btSolverBody* body_a = nullptr;
  btSolverBody* body_b = nullptr;
  // A fixed base's six velocity entries and unit responses are 0: its terms add nothing (the sums
  // are the same bit for bit) and its entries never change.
  int first_a = 0, end_a = 0, first_b = 0, end_b = 0;
  if (c.m_multiBodyA) {
    first_a = c.m_multiBodyA->hasFixedBase() ? 6 : 0;
    end_a = c.m_multiBodyA->getNumDofs() + 6;
    const btScalar* jacobian = jacobians + c.m_jacAindex;
    const btScalar* dv = delta_velocities + c.m_deltaVelAindex;
    for (int i = first_a; i < end_a; ++i) velocity_a += jacobian[i] * dv[i];
  } else if (c.m_solverBodyIdA >= 0) {
    body_a = &m_tmpSolverBodyPool[c.m_solverBodyIdA];
    velocity_a += c.m_contactNormal1.dot(body_a->internalGetDeltaLinearVelocity()) +
                  c.m_relpos1CrossNormal.dot(body_a->internalGetDeltaAngularVelocity());
  }
  if (c.m_multiBodyB) {
    first_b = c.m_multiBodyB->hasFixedBase() ? 6 : 0;
    end_b = c.m_multiBodyB->getNumDofs() + 6;
    const btScalar* jacobian = jacobians + c.m_jacBindex;
    const btScalar* dv = delta_velocities + c.m_deltaVelBindex;
    for (int i = first_b; i < end_b; ++i) velocity_b += jacobian[i] * dv[i];
  } else if (c.m_solverBodyIdB >= 0) {
    body_b = &m_tmpSolverBodyPool[c.m_solverBodyIdB];
    velocity_b += c.m_contactNormal2.dot(body_b->internalGetDeltaLinearVelocity()) +
                  c.m_relpos2CrossNormal.dot(body_b->internalGetDeltaAngularVelocity());
  }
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
  // The impulse's velocity change: the solver's accumulated one and the multibody's pending one
  // (Bullet updates both, DIRECTLY_UPDATE_VELOCITY_DURING_SOLVER_ITERATIONS).
  if (c.m_multiBodyA) {
    const btScalar* response = unit_responses + c.m_jacAindex;
    btScalar* dv = delta_velocities + c.m_deltaVelAindex;
    btScalar* v = pending_velocity_change(*c.m_multiBodyA);
    for (int i = first_a; i < end_a; ++i) {
      dv[i] += response[i] * delta_impulse;
      v[i] += response[i] * delta_impulse;
    }
  } else if (c.m_solverBodyIdA >= 0) {
    body_a->internalApplyImpulse(c.m_contactNormal1 * body_a->internalGetInvMass(),
                                 c.m_angularComponentA, delta_impulse);
  }
  if (c.m_multiBodyB) {
    const btScalar* response = unit_responses + c.m_jacBindex;
    btScalar* dv = delta_velocities + c.m_deltaVelBindex;
    btScalar* v = pending_velocity_change(*c.m_multiBodyB);
    for (int i = first_b; i < end_b; ++i) {
      dv[i] += response[i] * delta_impulse;
      v[i] += response[i] * delta_impulse;
    }
  } else if (c.m_solverBodyIdB >= 0) {
    body_b->internalApplyImpulse(c.m_contactNormal2 * body_b->internalGetInvMass(),
                                 c.m_angularComponentB, delta_impulse);
  }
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
