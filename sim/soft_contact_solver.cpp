#include "sim/soft_contact_solver.h"

#include <BulletCollision/NarrowPhaseCollision/btManifoldPoint.h>

namespace nsr::sim {

void SoftContactSolver::convertContacts(btPersistentManifold** manifolds, int manifold_count,
                                        const btContactSolverInfo& info) {
  btMultiBodyConstraintSolver::convertContacts(manifolds, manifold_count, info);
  const double dt = info.m_timeStep;
  const double k = parameters_.stiffness();
  const double b = parameters_.damping();

  // Normal rows. Bullet posed rhs = (erp * (-r) / dt - v) / A for a penetration r < 0 (and
  // (-v - r / dt) / A for a gap r > 0, a speculative row kept as it is).
  for (int i = 0; i < m_multiBodyNormalContactConstraints.size(); ++i) {
    btMultiBodySolverConstraint& row = m_multiBodyNormalContactConstraints[i];
    const auto* point = static_cast<const btManifoldPoint*>(row.m_originalContactPoint);
    const double A = row_inverse_mass(row);
    if (point == nullptr || A <= 0) continue;
    const double r = point->getDistance() + info.m_linearSlop;
    if (r > 0) continue;
    const double v = -(row.m_rhs / row.m_jacDiagABInv) - info.m_erp * r / dt;
    const double d = parameters_.impedance(r);
    const double a_ref = -b * v - k * d * r;
    pose_soft_row(row, v + dt * a_ref, v, (1.0 - d) / d * A);
  }

  // Friction rows: a_ref = -b v (no position term), with the impedance of their contact.
  for (int i = 0; i < m_multiBodyFrictionContactConstraints.size(); ++i) {
    btMultiBodySolverConstraint& row = m_multiBodyFrictionContactConstraints[i];
    const auto* point = static_cast<const btManifoldPoint*>(row.m_originalContactPoint);
    const double A = row_inverse_mass(row);
    if (point == nullptr || A <= 0) continue;
    const double r = point->getDistance() + info.m_linearSlop;
    if (r > 0) continue;
    const double v = -(row.m_rhs / row.m_jacDiagABInv);
    const double d = parameters_.impedance(r);
    pose_soft_row(row, v - dt * b * v, v, (1.0 - d) / d * A);
  }
}

}  // namespace nsr::sim
