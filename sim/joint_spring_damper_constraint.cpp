#include "sim/joint_spring_damper_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <algorithm>
#include <stdexcept>

#include "sim/robot_model.h"
#include "sim/soft_constraint.h"

namespace nsr::sim {

JointSpringDamperConstraint::JointSpringDamperConstraint(RobotModel& robot,
                                                         std::vector<JointDrive> drives)
    : RobotRowConstraint(robot,
                         drives.empty() ? -1 : robot.joints().at(drives.front().joint).bullet_link,
                         static_cast<int>(drives.size()), MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR),
      robot_(robot),
      drives_(std::move(drives)) {
  if (drives_.empty()) throw std::invalid_argument("JointSpringDamperConstraint: no drives");
  for (const JointDrive& drive : drives_) {
    if (drive.stiffness < 0 || drive.damping < 0)
      throw std::invalid_argument("joint drive '" + robot_.joints().at(drive.joint).name +
                                  "': negative stiffness or damping");
    velocity_indices_.push_back(robot_.joints().at(drive.joint).velocity_index);
  }
  m_maxAppliedImpulse = SIMD_INFINITY;
  finalizeMultiDof();
}

void JointSpringDamperConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();  // zero-filled
  for (int row = 0; row < getNumRows(); ++row) jacobianA(row)[velocity_indices_[row]] = 1;
  m_numDofsFinalized = m_jacSizeBoth;
}

void JointSpringDamperConstraint::createConstraintRows(btMultiBodyConstraintArray& rows,
                                                       btMultiBodyJacobianData& data,
                                                       const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  begin_rows();
  const double dt = info.m_timeStep;
  for (int row = 0; row < getNumRows(); ++row) {
    const JointDrive& drive = drives_[row];
    const double k_eff = drive.stiffness * dt + drive.damping;  // N s/m (or N m s/rad)
    if (k_eff <= 0) continue;
    btMultiBodySolverConstraint& solver_row = rows.expandNonInitializing();
    const double v_now =
        fill_robot_row(solver_row, data, jacobianA(row), -SIMD_INFINITY, SIMD_INFINITY);
    solver_row.m_orgConstraint = this;
    solver_row.m_orgDofIndex = row;
    // Implicit spring-damper: lambda = dt (kp (q* - q) - (kp dt + kd) qdot').
    const double q = robot_.joint_position(drive.joint);
    const double v_target = std::clamp(drive.stiffness * (drive.target_position - q) / k_eff,
                                       (drive.lower_limit - q) / dt, (drive.upper_limit - q) / dt);
    const double regulariser = 1.0 / (dt * k_eff);
    pose_soft_row(solver_row, v_target, v_now, regulariser);
  }
}

}  // namespace nsr::sim
