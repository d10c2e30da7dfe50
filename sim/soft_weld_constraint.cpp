#include "sim/soft_weld_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <cmath>

#include "sim/bullet_conversions.h"
#include "sim/mujoco_contact_solver.h"
#include "sim/mujoco_joint_inertia.h"
#include "sim/physics_world.h"
#include "sim/robot_model.h"

namespace nsr::sim {

SoftWeldConstraint::SoftWeldConstraint(RobotModel& robot, int frame,
                                       const SoftConstraintParameters& parameters,
                                       const SoftWeldOptions& options)
    : RobotRowConstraint(robot, robot.frames().at(frame).bullet_link, 6,
                         MULTIBODY_CONSTRAINT_FIXED),
      robot_(robot),
      frame_(frame),
      parameters_(parameters),
      options_(options) {
  m_maxAppliedImpulse = SIMD_INFINITY;
  X_WT_ = robot_.X_WF(frame_);
  finalizeMultiDof();
  robot_.world().add_substep_listener(this);
}

SoftWeldConstraint::~SoftWeldConstraint() { robot_.world().remove_substep_listener(this); }

void SoftWeldConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  m_numDofsFinalized = m_jacSizeBoth;
}

void SoftWeldConstraint::before_substep(double dt_s) {
  // Violation r: position of F minus target (rows 0-2), then the orientation rows (3-5).
  const Eigen::Isometry3d X_WF = robot_.X_WF(frame_);
  const Eigen::Vector3d position_error = X_WF.translation() - X_WT_.translation();
  Eigen::Vector3d orientation_error;
  std::array<btVector3, 3> angular_axes{btVector3(1, 0, 0), btVector3(0, 1, 0), btVector3(0, 0, 1)};
  if (!options_.mujoco_orientation_rows) {
    // The rotation vector taking the target orientation to F's, in world axes.
    const Eigen::AngleAxisd rotation_error(X_WF.linear() * X_WT_.linear().transpose());
    orientation_error = rotation_error.angle() * rotation_error.axis();
  } else {
    // MuJoCo's (mj_instantiateEquality, mjEQ_WELD): r_mj = imag(conj(q_F) q_T), rows
    // 0.5 imag(conj(q_F) (0, w_T - w_F) q_T). Here r = -r_mj so that the rows are +J_F:
    // d r / dt = 0.5 L w_F with L w = imag(conj(q_F) (0, w) q_T) (the shorter way round).
    const Eigen::Quaterniond q_F(X_WF.linear());
    const Eigen::Quaterniond q_T(X_WT_.linear());
    const double sign = (q_F.conjugate() * q_T).w() < 0 ? -1.0 : 1.0;
    orientation_error = -sign * (q_F.conjugate() * q_T).vec();
    Eigen::Matrix3d L;
    for (int e = 0; e < 3; ++e)
      L.col(e) =
          sign * (q_F.conjugate() * Eigen::Quaterniond(0, e == 0, e == 1, e == 2) * q_T).vec();
    for (int k = 0; k < 3; ++k)
      angular_axes[k] = btVector3(0.5 * L(k, 0), 0.5 * L(k, 1), 0.5 * L(k, 2));
  }
  // MuJoCo's impedance of an equality constraint depends on the norm of its whole violation.
  const double d = parameters_.impedance(
      std::sqrt(position_error.squaredNorm() + orientation_error.squaredNorm()));
  const double k = parameters_.stiffness();
  const double b = parameters_.damping();

  btMultiBody& body = *m_bodyA;
  const btScalar* qdot = body.getVelocityVector();
  const btVector3 p_WF = to_bullet(Eigen::Vector3d(X_WF.translation()));
  const btVector3 zero(0, 0, 0);
  // The rows' Jacobians: from MuJoCo's joint inertia's kinematics where the robot has one
  // (sim/mujoco_joint_inertia), else Bullet's.
  MujocoJointInertia* inertia = robot_.world().contact_solver().joint_inertia(&body);
  if (inertia != nullptr) inertia->update_kinematics();
  for (int row = 0; row < 6; ++row) {
    const int axis = row % 3;
    const bool angular = row >= 3;
    const btVector3 direction =
        angular ? angular_axes[axis] : btVector3(axis == 0, axis == 1, axis == 2);
    btScalar* jacobian = jacobianA(row);
    if (inertia != nullptr)
      inertia->point_jacobian(m_linkA, p_WF, angular ? direction : zero, angular ? zero : direction,
                              jacobian);
    else
      body.fillConstraintJacobianMultiDof(m_linkA, p_WF, angular ? direction : zero,
                                          angular ? zero : direction, jacobian, scratch_r_,
                                          scratch_v_, scratch_m_);
    double v = 0.0;  // row velocity at the start of the substep
    for (int i = 0; i < m_jacSizeA; ++i) v += jacobian[i] * qdot[i];
    const double r = angular ? orientation_error(axis) : position_error(axis);
    const double a_ref = -b * v - k * d * r;
    target_velocity_[row] = v + dt_s * a_ref;
  }
  impedance_ = d;
}

int SoftWeldConstraint::row_weight(int row) const {
  // MuJoCo 2.2.2's mj_diagApprox compares efc_type with mjEQ_WELD to reset its weld row counter,
  // so the counter restarts at every row and all six rows take the translational invweight0
  // (measured: efc_R 0.00241 on every weld row of the Fetch scene).
  if (options_.mujoco_orientation_rows) return 0;
  return row / 3;
}

void SoftWeldConstraint::createConstraintRows(btMultiBodyConstraintArray& rows,
                                              btMultiBodyJacobianData& data,
                                              const btContactSolverInfo& /*info*/) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  begin_rows();
  // Fill the six rows first: their A_ii are known only then.
  const int first = rows.size();
  for (int row = 0; row < 6; ++row) {
    btMultiBodySolverConstraint& solver_row = rows.expandNonInitializing();
    solver_row_velocity_[row] =
        fill_robot_row(solver_row, data, jacobianA(row), -SIMD_INFINITY, SIMD_INFINITY);
    solver_row.m_orgConstraint = this;
    solver_row.m_orgDofIndex = row;
  }
  // The inverse weights, once, from the first substep's rows (MuJoCo's invweight0).
  if (inverse_weight_[0] <= 0) {
    // MuJoCo's body_invweight0 (at qpos0: here the first substep's configuration).
    const Eigen::Vector2d weight =
        robot_.mujoco_inverse_weight(m_linkA, robot_.X_WF(frame_).translation());
    inverse_weight_ = {weight[0], weight[1]};
    if (options_.translation_inverse_weight > 0)
      inverse_weight_[0] = options_.translation_inverse_weight;
  }
  const double regulariser_per_weight = (1.0 - impedance_) / impedance_;
  for (int row = 0; row < 6; ++row)
    pose_soft_row(rows[first + row], target_velocity_[row], solver_row_velocity_[row],
                  regulariser_per_weight * inverse_weight_[row_weight(row)]);
}

}  // namespace nsr::sim
