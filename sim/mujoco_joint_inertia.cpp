#include "sim/mujoco_joint_inertia.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/bullet_conversions.h"

namespace nsr::sim {

MujocoJointInertia::MujocoJointInertia(btMultiBody& multibody, std::vector<Joint> joints,
                                       double timestep_s)
    : multibody_(multibody), dofs_(multibody.getNumDofs()) {
  if (!multibody.hasFixedBase())
    throw std::invalid_argument("MujocoJointInertia: the multibody must have a fixed base");
  const int links = multibody.getNumLinks();
  dof_of_link_.assign(links, -1);
  for (int i = 0; i < links; ++i) {
    const btMultibodyLink& link = multibody.getLink(i);
    if (link.m_dofCount > 1 ||
        (link.m_dofCount == 1 && link.m_jointType != btMultibodyLink::eRevolute &&
         link.m_jointType != btMultibodyLink::ePrismatic))
      throw std::invalid_argument("MujocoJointInertia: link " + std::to_string(i) +
                                  " has a joint other than revolute, prismatic or fixed");
    if (link.m_dofCount == 1) dof_of_link_[i] = link.m_dofOffset;
  }
  armature_ = Eigen::VectorXd::Zero(dofs_);
  damping_ = Eigen::VectorXd::Zero(dofs_);
  for (const Joint& joint : joints) {
    if (joint.velocity_index < 6 || joint.velocity_index >= 6 + dofs_)
      throw std::invalid_argument("MujocoJointInertia: velocity index " +
                                  std::to_string(joint.velocity_index) + " outside 6.." +
                                  std::to_string(5 + dofs_));
    if (joint.armature < 0 || joint.damping < 0)
      throw std::invalid_argument("MujocoJointInertia: armature and damping must be >= 0");
    armature_[joint.velocity_index - 6] = joint.armature;
    damping_[joint.velocity_index - 6] = timestep_s * joint.damping;
  }
  R_WL_.resize(links);
  p_BL_.resize(links);
  axis_w_.resize(links);
  axis_v_.resize(links);
  composite_mass_.resize(links);
  composite_moment_.resize(links);
  composite_inertia_.resize(links);
  link_moment_.resize(links);
  link_inertia_.resize(links);
  for (auto* vectors : {&velocity_w_, &velocity_v_, &acceleration_w_, &acceleration_v_,
                        &force_moment_, &force_linear_})
    vectors->resize(links);
  mass_ = Eigen::MatrixXd::Zero(dofs_, dofs_);
  scratch_matrix_ = Eigen::MatrixXd::Zero(dofs_, dofs_);
  for (Cholesky* cholesky : {&factor_, &damped_}) {
    cholesky->lower.assign(dofs_ * dofs_, 0.0);
    cholesky->inverse_diagonal.assign(dofs_, 0.0);
  }
  scratch_dv_ = Eigen::VectorXd::Zero(dofs_);
  scratch_rhs_ = Eigen::VectorXd::Zero(dofs_);
  inverse_ = Eigen::MatrixXd::Zero(dofs_, dofs_);
  scratch_lower_inverse_.assign(dofs_ * dofs_, 0.0);
  applied_ = Eigen::VectorXd::Zero(6 + dofs_);
  free_force_ = Eigen::VectorXd::Zero(dofs_);
}

// ---------------------------------------------------------------------------------------------
// The joint-space inertia
// ---------------------------------------------------------------------------------------------

void MujocoJointInertia::update_kinematics() {
  kinematics_current_ = true;
  const int links = multibody_.getNumLinks();
  // Kinematics from Bullet's cached joint transforms, as fillConstraintJacobianMultiDof walks
  // them: rot_from_world of a link is its parent's turned by the parent-to-link rotation, and
  // its centre of mass lies m_cachedRVector (in the link's frame) from its parent's.
  const Eigen::Matrix3d R_BW = to_eigen(btMatrix3x3(multibody_.getWorldToBaseRot()));
  for (int i = 0; i < links; ++i) {
    const btMultibodyLink& link = multibody_.getLink(i);
    const Eigen::Matrix3d R_LP = to_eigen(btMatrix3x3(link.m_cachedRotParentToThis));
    const Eigen::Matrix3d R_LW =
        R_LP * (link.m_parent < 0 ? R_BW : Eigen::Matrix3d(R_WL_[link.m_parent].transpose()));
    R_WL_[i] = R_LW.transpose();
    const Eigen::Vector3d p_BP = link.m_parent < 0 ? Eigen::Vector3d::Zero() : p_BL_[link.m_parent];
    p_BL_[i] = p_BP + R_WL_[i] * to_eigen(link.m_cachedRVector);
    // The joint's motion per unit velocity: Bullet's axes (top: angular, bottom: the velocity of
    // the link's centre of mass) in the world, the velocity taken at the base's origin.
    if (dof_of_link_[i] >= 0) {
      const Eigen::Vector3d v_L = R_WL_[i] * to_eigen(link.getAxisBottom(0));
      if (link.m_jointType == btMultibodyLink::eRevolute) {
        axis_w_[i] = R_WL_[i] * to_eigen(link.getAxisTop(0));
        axis_v_[i] = v_L - axis_w_[i].cross(p_BL_[i]);
      } else {
        axis_w_[i].setZero();
        axis_v_[i] = v_L;
      }
    }
  }
}

void MujocoJointInertia::compute_mass_matrix() {
  const int links = multibody_.getNumLinks();
  for (int i = 0; i < links; ++i) {
    // The link's own spatial inertia about the base's origin.
    const double m = multibody_.getLinkMass(i);
    const Eigen::Vector3d& p = p_BL_[i];
    link_moment_[i] = m * p;
    link_inertia_[i] =
        R_WL_[i] * to_eigen(multibody_.getLinkInertia(i)).asDiagonal() * R_WL_[i].transpose() +
        m * (p.squaredNorm() * Eigen::Matrix3d::Identity() - p * p.transpose());
    composite_mass_[i] = m;
    composite_moment_[i] = link_moment_[i];
    composite_inertia_[i] = link_inertia_[i];
  }
  // Composite bodies: each subtree summed into its root (Bullet numbers parents before children).
  for (int i = links - 1; i >= 0; --i) {
    const int parent = multibody_.getLink(i).m_parent;
    if (parent < 0) continue;
    composite_mass_[parent] += composite_mass_[i];
    composite_moment_[parent] += composite_moment_[i];
    composite_inertia_[parent] += composite_inertia_[i];
  }
  // M(i, j) = S_j . (I_i S_i) for j = i and every ancestor of i (I_i: i's composite body).
  for (int i = 0; i < links; ++i) {
    const int dof_i = dof_of_link_[i];
    if (dof_i < 0) continue;
    const Eigen::Vector3d& w = axis_w_[i];
    const Eigen::Vector3d& v = axis_v_[i];
    const Eigen::Vector3d& h = composite_moment_[i];
    const Eigen::Vector3d momentum = composite_mass_[i] * v - h.cross(w);
    const Eigen::Vector3d angular_momentum = composite_inertia_[i] * w + h.cross(v);
    for (int j = i; j >= 0; j = multibody_.getLink(j).m_parent) {
      const int dof_j = dof_of_link_[j];
      if (dof_j < 0) continue;
      const double entry = axis_w_[j].dot(angular_momentum) + axis_v_[j].dot(momentum);
      mass_(dof_i, dof_j) = entry;
      mass_(dof_j, dof_i) = entry;
    }
  }
}

void MujocoJointInertia::factor(const Eigen::MatrixXd& matrix, Cholesky& cholesky) const {
  // Cholesky-Banachiewicz, row by row: L_ij = (A_ij - sum_k<j L_ik L_jk) / L_jj.
  const int n = dofs_;
  double* L = cholesky.lower.data();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      double sum = matrix(i, j);
      for (int k = 0; k < j; ++k) sum -= L[i * n + k] * L[j * n + k];
      if (i == j) {
        // A matrix that is not positive definite (a non-finite state) leaves NaN, which the
        // simulator's state checks report.
        const double diagonal = std::sqrt(sum);
        L[i * n + i] = diagonal;
        cholesky.inverse_diagonal[i] = 1.0 / diagonal;
      } else {
        L[i * n + j] = sum * cholesky.inverse_diagonal[j];
      }
    }
  }
}

void MujocoJointInertia::invert(const Cholesky& cholesky) {
  // X = L^-1 row by row (each row an independent sweep over the ones above it, which vectorises,
  // unlike n sequential triangular solves), then (L L^T)^-1 = X^T X as n rank-one updates. X is
  // lower triangular: row k is zero beyond entry k, so each sweep and update runs over the first
  // k + 1 entries only (the terms left out add exact zeros: the result is the same bit for bit).
  const int n = dofs_;
  const double* L = cholesky.lower.data();
  double* X = scratch_lower_inverse_.data();
  for (int i = 0; i < n; ++i) {
    double* x_i = X + i * n;
    for (int j = 0; j < n; ++j) x_i[j] = (i == j) ? 1.0 : 0.0;
    for (int k = 0; k < i; ++k) {
      const double l = L[i * n + k];
      const double* x_k = X + k * n;
      for (int j = 0; j <= k; ++j) x_i[j] -= l * x_k[j];
    }
    const double scale = cholesky.inverse_diagonal[i];
    for (int j = 0; j <= i; ++j) x_i[j] *= scale;
  }
  inverse_.setZero();
  for (int k = 0; k < n; ++k) {
    const double* x_k = X + k * n;
    for (int j = 0; j <= k; ++j) {
      double* column = inverse_.col(j).data();
      const double x_kj = x_k[j];
      for (int i = 0; i <= k; ++i) column[i] += x_k[i] * x_kj;
    }
  }
}

void MujocoJointInertia::solve_in_place(const Cholesky& cholesky, double* x) const {
  const int n = dofs_;
  const double* L = cholesky.lower.data();
  for (int i = 0; i < n; ++i) {  // L y = x
    double sum = x[i];
    for (int k = 0; k < i; ++k) sum -= L[i * n + k] * x[k];
    x[i] = sum * cholesky.inverse_diagonal[i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T z = y
    double sum = x[i];
    for (int k = i + 1; k < n; ++k) sum -= L[k * n + i] * x[k];
    x[i] = sum * cholesky.inverse_diagonal[i];
  }
}

// ---------------------------------------------------------------------------------------------
// One substep
// ---------------------------------------------------------------------------------------------

void MujocoJointInertia::prepare_factors() {
  if (!kinematics_current_) update_kinematics();
  compute_mass_matrix();
  // Off-tree entries (two dofs on different branches) stay 0 from the construction.
  scratch_matrix_ = mass_;
  scratch_matrix_.diagonal() += armature_;
  factor(scratch_matrix_, factor_);
  invert(factor_);
  scratch_matrix_.diagonal() += damping_;
  factor(scratch_matrix_, damped_);
  factors_current_ = true;
}

void MujocoJointInertia::begin_solve(const std::vector<double>& v_start) {
  if (!factors_current_) prepare_factors();
  if (!free_motion_stepped_) {
    // Bullet's free velocity change: h M^-1 f -> h (M + A)^-1 f = (M + A)^-1 M dv.
    const btScalar* v = multibody_.getVelocityVector();
    for (int i = 0; i < dofs_; ++i) scratch_dv_[i] = v[6 + i] - v_start[6 + i];
    scratch_rhs_.noalias() = mass_ * scratch_dv_;
    solve_in_place(factor_, scratch_rhs_.data());
    // Applied as a change of the velocity vector (6 + dofs; the base's part 0).
    applied_.setZero();
    applied_.tail(dofs_) = scratch_rhs_ - scratch_dv_;
    multibody_.applyDeltaVeeMultiDof(applied_.data(), 1.0);
  }
  active_ = true;
}

// ---------------------------------------------------------------------------------------------
// The free motion
// ---------------------------------------------------------------------------------------------

void MujocoJointInertia::free_force(Eigen::VectorXd& force) {
  const int links = multibody_.getNumLinks();
  const btScalar* qdot = multibody_.getVelocityVector() + 6;
  // Outwards: each link's spatial velocity V = V_parent + S qdot and, with zero joint
  // accelerations, spatial acceleration A = A_parent + V x (S qdot) (the fixed base's 0). Then
  // the force the link needs, I A + V x* (I V), less the forces applied to it (gravity among
  // them).
  for (int i = 0; i < links; ++i) {
    const int parent = multibody_.getLink(i).m_parent;
    Eigen::Vector3d w = parent < 0 ? Eigen::Vector3d::Zero() : velocity_w_[parent];
    Eigen::Vector3d v = parent < 0 ? Eigen::Vector3d::Zero() : velocity_v_[parent];
    Eigen::Vector3d a_w = parent < 0 ? Eigen::Vector3d::Zero() : acceleration_w_[parent];
    Eigen::Vector3d a_v = parent < 0 ? Eigen::Vector3d::Zero() : acceleration_v_[parent];
    if (dof_of_link_[i] >= 0) {
      const Eigen::Vector3d s_w = axis_w_[i] * qdot[dof_of_link_[i]];
      const Eigen::Vector3d s_v = axis_v_[i] * qdot[dof_of_link_[i]];
      w += s_w;
      v += s_v;
      a_w += w.cross(s_w);
      a_v += w.cross(s_v) + v.cross(s_w);
    }
    velocity_w_[i] = w;
    velocity_v_[i] = v;
    acceleration_w_[i] = a_w;
    acceleration_v_[i] = a_v;
    // The spatial inertia about the base's origin: (moment, force) = (I_O w + h x v, m v - h x w).
    const double m = multibody_.getLinkMass(i);
    const Eigen::Vector3d& h = link_moment_[i];
    const Eigen::Matrix3d& I_O = link_inertia_[i];
    const Eigen::Vector3d momentum_moment = I_O * w + h.cross(v);
    const Eigen::Vector3d momentum_linear = m * v - h.cross(w);
    const Eigen::Vector3d applied_force = to_eigen(multibody_.getLinkForce(i));
    force_moment_[i] = I_O * a_w + h.cross(a_v) + w.cross(momentum_moment) +
                       v.cross(momentum_linear) - p_BL_[i].cross(applied_force) -
                       to_eigen(multibody_.getLinkTorque(i));
    force_linear_[i] = m * a_v - h.cross(a_w) + w.cross(momentum_linear) - applied_force;
  }
  // Inwards: each joint takes S . F of its subtree; tau - c = the joint torque less that.
  for (int i = links - 1; i >= 0; --i) {
    const int dof = dof_of_link_[i];
    if (dof >= 0)
      force[dof] = multibody_.getJointTorque(i) -
                   (axis_w_[i].dot(force_moment_[i]) + axis_v_[i].dot(force_linear_[i]));
    const int parent = multibody_.getLink(i).m_parent;
    if (parent < 0) continue;
    force_moment_[parent] += force_moment_[i];
    force_linear_[parent] += force_linear_[i];
  }
}

void MujocoJointInertia::step_free_motion(double dt_s) {
  prepare_factors();
  free_force(free_force_);
  solve_in_place(factor_, free_force_.data());
  applied_.setZero();
  applied_.tail(dofs_) = dt_s * free_force_;
  multibody_.applyDeltaVeeMultiDof(applied_.data(), 1.0);
  free_motion_stepped_ = true;
}

void MujocoJointInertia::solve(const btScalar* jacobian, btScalar* delta) const {
  for (int i = 0; i < 6 + dofs_; ++i) delta[i] = 0.0;
  Eigen::Map<Eigen::VectorXd> result(delta + 6, dofs_);
  for (int k = 0; k < dofs_; ++k)
    if (jacobian[6 + k] != 0) result += jacobian[6 + k] * inverse_.col(k);
}

void MujocoJointInertia::point_jacobian(int link, const btVector3& p_WC, const btVector3& angular_W,
                                        const btVector3& linear_W, btScalar* jacobian) const {
  for (int i = 0; i < 6 + dofs_; ++i) jacobian[i] = 0.0;
  const Eigen::Vector3d p_BC = to_eigen(p_WC - multibody_.getBasePos());
  const Eigen::Vector3d linear = to_eigen(linear_W);
  const Eigen::Vector3d angular = to_eigen(angular_W);
  // Per unit velocity of an ancestor's joint: linear . (v_B + omega x p_BC) + angular . omega
  // = linear . v_B + (p_BC x linear + angular) . omega.
  const Eigen::Vector3d moment = p_BC.cross(linear) + angular;
  for (int j = link; j >= 0; j = multibody_.getLink(j).m_parent) {
    const int dof = dof_of_link_[j];
    if (dof < 0) continue;
    jacobian[6 + dof] = linear.dot(axis_v_[j]) + moment.dot(axis_w_[j]);
  }
}

void MujocoJointInertia::row_response(btMultiBody& multibody, const MujocoJointInertia* inertia,
                                      const btScalar* jacobian, btScalar* delta,
                                      btAlignedObjectArray<btScalar>& scratch_r,
                                      btAlignedObjectArray<btVector3>& scratch_v) {
  if (inertia != nullptr) {
    inertia->solve(jacobian, delta);
    return;
  }
  multibody.calcAccelerationDeltasMultiDof(jacobian, delta, scratch_r, scratch_v);
}

void MujocoJointInertia::end_solve(const std::vector<double>& v_start) {
  // dv = v_free + the solver's impulses - v_start, then dv -> (M + A + h D)^-1 (M + A) dv.
  const btScalar* v = multibody_.getVelocityVector();
  const btScalar* dv_solver = multibody_.getDeltaVelocityVector();
  for (int i = 0; i < dofs_; ++i) scratch_dv_[i] = v[6 + i] + dv_solver[6 + i] - v_start[6 + i];
  scratch_rhs_.noalias() = mass_ * scratch_dv_;
  scratch_rhs_ += armature_.cwiseProduct(scratch_dv_);
  solve_in_place(damped_, scratch_rhs_.data());
  applied_.setZero();
  applied_.tail(dofs_) = scratch_rhs_ - scratch_dv_;
  multibody_.applyDeltaVeeMultiDof(applied_.data(), 1.0);
  active_ = false;
  kinematics_current_ = false;  // the configuration moves next
  factors_current_ = false;
  free_motion_stepped_ = false;
}

}  // namespace nsr::sim
