// MujocoContactSolver's Newton solve of a substep's rows (the rest of the class is in
// mujoco_contact_solver.cpp and mujoco_contact_solver_iteration.cpp): Bullet's rows posed as the
// soft rows of sim/primal_newton_solver, solved together, and the result handed back to Bullet
// as its sweeps would leave it (the rows' impulses and the bodies' velocity changes).

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "sim/mujoco_contact_solver.h"
#include "sim/mujoco_joint_inertia.h"

namespace nsr::sim {
namespace {

// D = this x jacDiagABInv for a hard row (R = A / this).
constexpr double kHardRowStiffnessFactor = 1e6;

}  // namespace

btScalar MujocoContactSolver::solveGroupCacheFriendlyIterations(
    btCollisionObject** bodies, int numBodies, btPersistentManifold** manifoldPtr, int numManifolds,
    btTypedConstraint** constraints, int numConstraints, const btContactSolverInfo& infoGlobal,
    btIDebugDraw* debugDrawer) {
  if (newton_solver_ && !bullet_sweep_ && solve_by_newton()) return 0;
  return btMultiBodyConstraintSolver::solveGroupCacheFriendlyIterations(
      bodies, numBodies, manifoldPtr, numManifolds, constraints, numConstraints, infoGlobal,
      debugDrawer);
}

bool MujocoContactSolver::solve_by_newton() {
  // Only our kind of rows: none of Bullet's rigid-body rows or friction rows.
  if (m_tmpSolverContactConstraintPool.size() > 0 ||
      m_tmpSolverNonContactConstraintPool.size() > 0 ||
      m_tmpSolverContactFrictionConstraintPool.size() > 0 ||
      m_multiBodyFrictionContactConstraints.size() > 0 ||
      m_multiBodySpinningFrictionContactConstraints.size() > 0 ||
      m_multiBodyTorsionalFrictionContactConstraints.size() > 0)
    return false;

  // The rows (soft, not disabled) and the bodies they move.
  newton_rows_.clear();
  newton_bodies_.clear();
  int dofs = 0;
  // A body's place among the Newton problem's bodies (a multibody, or else a solver body), or
  // -1; add_body appends one not there yet.
  const auto find_body = [&](const btMultiBody* multibody, int solver_body) {
    for (int b = 0; b < static_cast<int>(newton_bodies_.size()); ++b)
      if (newton_bodies_[b].multibody == multibody &&
          (multibody != nullptr || newton_bodies_[b].solver_body == solver_body))
        return b;
    return -1;
  };
  const auto add_body = [&](btMultiBody* multibody, int solver_body) {
    if (find_body(multibody, solver_body) >= 0) return;
    newton_bodies_.push_back({multibody, multibody != nullptr ? -1 : solver_body, dofs});
    dofs += multibody != nullptr ? multibody->getNumDofs() : 6;
  };
  // A rigid side that moves (not the fixed body, not a static or kinematic one).
  const auto moving_solver_body = [&](int id) {
    if (id < 0) return false;
    const btSolverBody& body = m_tmpSolverBodyPool[id];
    return body.m_originalBody != nullptr && body.m_originalBody->getInvMass() > 0;
  };
  // A moving rigid body with a locked axis (a linear or angular factor not 1) is not posed.
  const auto free_solver_body = [&](int id) {
    const btRigidBody& rigid = *m_tmpSolverBodyPool[id].m_originalBody;
    return rigid.getLinearFactor() == btVector3(1, 1, 1) &&
           rigid.getAngularFactor() == btVector3(1, 1, 1);
  };
  for (btAlignedObjectArray<btMultiBodySolverConstraint>* rows :
       {&m_multiBodyNonContactConstraints, &m_multiBodyNormalContactConstraints}) {
    for (int i = 0; i < rows->size(); ++i) {
      btMultiBodySolverConstraint& row = (*rows)[i];
      if (!(row.m_jacDiagABInv > 0)) continue;  // disabled: moves nothing
      // (A hard row, cfm 0, as Bullet's own joint limits on the fingers, is posed nearly hard.)
      for (btMultiBody* multibody : {row.m_multiBodyA, row.m_multiBodyB}) {
        if (multibody == nullptr) continue;
        if (!multibody->hasFixedBase() || active_joint_inertia(multibody) == nullptr) return false;
        add_body(multibody, -1);
      }
      for (const int id : {row.m_multiBodyA == nullptr ? row.m_solverBodyIdA : -1,
                           row.m_multiBodyB == nullptr ? row.m_solverBodyIdB : -1}) {
        if (!moving_solver_body(id)) continue;
        if (!free_solver_body(id)) return false;
        add_body(nullptr, id);
      }
      newton_rows_.push_back(&row);
    }
  }
  if (newton_rows_.empty() || dofs == 0) return false;

  // M: each multibody's M + A (MujocoJointInertia), each rigid body's mass and world inertia.
  const int r = static_cast<int>(newton_rows_.size());
  newton_.resize(dofs, r);
  newton_.mass.setZero();
  newton_start_.resize(dofs);
  for (const NewtonBody& body : newton_bodies_) {
    if (body.multibody != nullptr) {
      const MujocoJointInertia& inertia = *active_joint_inertia(body.multibody);
      const int n = body.multibody->getNumDofs();
      newton_.mass.block(body.offset, body.offset, n, n) = inertia.mass_matrix();
      newton_.mass.diagonal().segment(body.offset, n) += inertia.armature();
      const btScalar* dv = &m_data.m_deltaVelocities[body.multibody->getCompanionId() + 6];
      for (int k = 0; k < n; ++k) newton_start_[body.offset + k] = dv[k];
    } else {
      btSolverBody& solver_body = m_tmpSolverBodyPool[body.solver_body];
      const btRigidBody& rigid = *solver_body.m_originalBody;
      const btMatrix3x3 inertia = rigid.getInvInertiaTensorWorld().inverse();
      for (int a = 0; a < 3; ++a) {
        newton_.mass(body.offset + a, body.offset + a) = 1.0 / rigid.getInvMass();
        for (int b = 0; b < 3; ++b)
          newton_.mass(body.offset + 3 + a, body.offset + 3 + b) = inertia[a][b];
        newton_start_[body.offset + a] = solver_body.internalGetDeltaLinearVelocity()[a];
        newton_start_[body.offset + 3 + a] = solver_body.internalGetDeltaAngularVelocity()[a];
      }
    }
  }
  // The rows: J over the dofs (a multibody side's moving entries, a rigid side's linear and
  // angular parts), b = rhs / jacDiagABInv (the wanted J x), D = 1 / R = jacDiagABInv / cfm.
  newton_.jacobian.topRows(r).setZero();
  for (int i = 0; i < r; ++i) {
    const btMultiBodySolverConstraint& row = *newton_rows_[i];
    for (int side = 0; side < 2; ++side) {
      btMultiBody* multibody = side == 0 ? row.m_multiBodyA : row.m_multiBodyB;
      const int solver_body = side == 0 ? row.m_solverBodyIdA : row.m_solverBodyIdB;
      const int b = find_body(multibody, multibody != nullptr ? -1 : solver_body);
      if (b < 0) continue;  // the fixed body, or a static one
      const int offset = newton_bodies_[b].offset;
      if (multibody != nullptr) {
        const btScalar* jacobian =
            &m_data.m_jacobians[side == 0 ? row.m_jacAindex : row.m_jacBindex] + 6;
        for (int k = 0; k < multibody->getNumDofs(); ++k)
          newton_.jacobian(i, offset + k) += jacobian[k];
      } else {
        const btVector3& linear = side == 0 ? row.m_contactNormal1 : row.m_contactNormal2;
        const btVector3& angular = side == 0 ? row.m_relpos1CrossNormal : row.m_relpos2CrossNormal;
        for (int a = 0; a < 3; ++a) {
          newton_.jacobian(i, offset + a) += linear[a];
          newton_.jacobian(i, offset + 3 + a) += angular[a];
        }
      }
    }
    newton_.target[i] = row.m_rhs / row.m_jacDiagABInv;
    // A hard row (cfm 0: jacDiagABInv = 1 / A) gets R = 1e-6 A, which holds it to a millionth.
    newton_.stiffness[i] = row.m_cfm > 0 ? row.m_jacDiagABInv / row.m_cfm
                                         : kHardRowStiffnessFactor * row.m_jacDiagABInv;
    newton_.lower[i] = row.m_lowerLimit;
    newton_.upper[i] = row.m_upperLimit;
  }

  newton_x_ = newton_start_;
  newton_iterations_ += newton_.solve(newton_x_);
  ++newton_substeps_;

  // Back to Bullet: the rows' impulses, and each body's velocity change as the sweeps keep it
  // (a multibody's in the solver's array and its own pending change, a rigid body's in its solver
  // body).
  for (int i = 0; i < r; ++i) newton_rows_[i]->m_appliedImpulse = newton_.impulses()[i];
  for (const NewtonBody& body : newton_bodies_) {
    if (body.multibody != nullptr) {
      const int n = body.multibody->getNumDofs();
      btScalar* dv = &m_data.m_deltaVelocities[body.multibody->getCompanionId() + 6];
      btScalar* pending = pending_velocity_change(*body.multibody) + 6;
      for (int k = 0; k < n; ++k) {
        pending[k] += newton_x_[body.offset + k] - newton_start_[body.offset + k];
        dv[k] = newton_x_[body.offset + k];
      }
      body.multibody->setPosUpdated(false);
    } else {
      btSolverBody& solver_body = m_tmpSolverBodyPool[body.solver_body];
      for (int a = 0; a < 3; ++a) {
        solver_body.internalGetDeltaLinearVelocity()[a] = newton_x_[body.offset + a];
        solver_body.internalGetDeltaAngularVelocity()[a] = newton_x_[body.offset + 3 + a];
      }
    }
  }
  return true;
}

}  // namespace nsr::sim
