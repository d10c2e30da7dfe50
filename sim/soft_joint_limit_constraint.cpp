#include "sim/soft_joint_limit_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <stdexcept>

#include "sim/robot_model.h"

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

SoftJointLimitConstraint::SoftJointLimitConstraint(RobotModel& robot, std::vector<int> joints,
                                                   const SoftConstraintParameters& parameters,
                                                   std::vector<double> inverse_weights)
    // One row per joint at most (a joint is past one of its limits at a time).
    : RobotRowConstraint(robot, joints.empty() ? -1 : robot.joints().at(joints.front()).bullet_link,
                         static_cast<int>(joints.size()), MULTIBODY_CONSTRAINT_LIMIT),
      robot_(robot),
      joints_(std::move(joints)),
      parameters_(parameters),
      start_velocities_(joints_.size(), 0.0),
      inverse_weights_(std::move(inverse_weights)) {
  if (joints_.empty()) throw std::invalid_argument("SoftJointLimitConstraint: no joints");
  if (inverse_weights_.empty()) inverse_weights_.assign(joints_.size(), 0.0);
  if (inverse_weights_.size() != joints_.size())
    throw std::invalid_argument("SoftJointLimitConstraint: one inverse weight per joint");
  for (int joint : joints_)
    if (!robot_.joints().at(joint).has_limits)
      throw std::invalid_argument("soft joint limit: joint '" + robot_.joints()[joint].name +
                                  "' has no limits");
  m_maxAppliedImpulse = SIMD_INFINITY;
  finalizeMultiDof();
  robot_.world().add_substep_listener(this);
}

SoftJointLimitConstraint::~SoftJointLimitConstraint() {
  robot_.world().remove_substep_listener(this);
}

void SoftJointLimitConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();  // zero-filled; the rows set their own entry
  m_numDofsFinalized = m_jacSizeBoth;
}

// ---------------------------------------------------------------------------------------------
// Per substep
// ---------------------------------------------------------------------------------------------

void SoftJointLimitConstraint::before_substep(double) {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    start_velocities_[i] = robot_.joint_velocity(joints_[i]);
}

void SoftJointLimitConstraint::createConstraintRows(btMultiBodyConstraintArray& rows,
                                                    btMultiBodyJacobianData& data,
                                                    const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  begin_rows();
  const double dt = info.m_timeStep;
  for (int row = 0; row < getNumRows(); ++row) {
    const JointInfo& joint = robot_.joints()[joints_[row]];
    btScalar* jacobian = jacobianA(row);
    // MuJoCo's dof_invweight0, once: (M^-1)_ii, the joint's mobility under a unit force.
    if (inverse_weights_[row] <= 0)
      inverse_weights_[row] = robot_.mujoco_dof_inverse_weight(joints_[row]);
    // The violated side: r = q - lower (pushing up) or upper - q (pushing down), active below 0.
    const double q = robot_.joint_position(joints_[row]);
    const double sign = q < joint.lower ? 1.0 : -1.0;
    const double r = sign > 0 ? q - joint.lower : joint.upper - q;
    if (!(r < 0)) continue;
    for (int i = 0; i < m_jacSizeA; ++i) jacobian[i] = i == joint.velocity_index ? sign : 0;

    btMultiBodySolverConstraint& solver_row = rows.expandNonInitializing();
    const double v_now = fill_robot_row(solver_row, data, jacobian, 0.0, SIMD_INFINITY);
    solver_row.m_orgConstraint = this;
    solver_row.m_orgDofIndex = row;
    const double d = parameters_.impedance(r);
    const double v = sign * start_velocities_[row];
    const double a_ref = -parameters_.damping() * v - parameters_.stiffness() * d * r;
    pose_soft_row(solver_row, v + dt * a_ref, v_now, (1.0 - d) / d * inverse_weights_[row]);
  }
}

}  // namespace nsr::sim
