#include "sim/mujoco_joint_inertia.h"

#include <stdexcept>
#include <string>

namespace nsr::sim {

MujocoJointInertia::MujocoJointInertia(btMultiBody& multibody, std::vector<Joint> joints,
                                       double timestep_s)
    : multibody_(multibody),
      joints_(std::move(joints)),
      timestep_s_(timestep_s),
      size_(6 + multibody.getNumDofs()) {
  const int k = static_cast<int>(joints_.size());
  for (const Joint& joint : joints_) {
    if (joint.velocity_index < 6 || joint.velocity_index >= size_)
      throw std::invalid_argument("MujocoJointInertia: velocity index " +
                                  std::to_string(joint.velocity_index) + " outside 6.." +
                                  std::to_string(size_ - 1));
    if (joint.armature < 0 || joint.damping < 0)
      throw std::invalid_argument("MujocoJointInertia: armature and damping must be >= 0");
  }
  is_joint_.assign(size_, 0);
  for (const Joint& joint : joints_) is_joint_[joint.velocity_index] = 1;
  G_.resize(size_, k);
  GK_.resize(size_, k);
  H_.resize(size_, k);
  damping_gain_.resize(k, k);
  scratch_kk_.resize(k, k);
  EtG_.resize(k, k);
  K_.resize(k, k);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(k);
  damping_.resize(k);
  for (int j = 0; j < k; ++j) damping_[j] = timestep_s_ * joints_[j].damping;
  scratch_k_.resize(k);
  correct_scratch_.resize(k);
  scratch_n_.resize(size_);
  unit_force_.assign(size_, 0.0);
  mobility_.assign(size_, 0.0);
}

// ---------------------------------------------------------------------------------------------
// One substep
// ---------------------------------------------------------------------------------------------

void MujocoJointInertia::begin_solve(const std::vector<double>& v_start) {
  const int k = static_cast<int>(joints_.size());
  // G = M^-1 E: Bullet's mobility under a unit force on each armature joint.
  for (int j = 0; j < k; ++j) {
    unit_force_[joints_[j].velocity_index] = 1.0;
    multibody_.calcAccelerationDeltasMultiDof(unit_force_.data(), mobility_.data(), scratch_r_,
                                              scratch_v_);
    unit_force_[joints_[j].velocity_index] = 0.0;
    for (int i = 0; i < size_; ++i) G_(i, j) = mobility_[i];
  }
  // K = (A^-1 + E^T G)^-1 = (I + A E^T G)^-1 A (defined for a zero armature too), then G K
  // and H = (M + A)^-1 E = G - G K E^T G.
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) EtG_(i, j) = G_(joints_[i].velocity_index, j);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) scratch_kk_(i, j) = (i == j) + joints_[i].armature * EtG_(i, j);
  lu_.compute(scratch_kk_);
  K_ = lu_.inverse();
  for (int j = 0; j < k; ++j) K_.col(j) *= joints_[j].armature;
  GK_.noalias() = G_ * K_;
  H_ = G_;
  H_.noalias() -= GK_ * EtG_;
  // The implicit damping's gain (I + B S)^-1 B, S = E^T H, B = h D (diagonal).
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      scratch_kk_(i, j) = (i == j) + damping_[i] * H_(joints_[i].velocity_index, j);
  lu_.compute(scratch_kk_);
  damping_gain_ = lu_.inverse();
  for (int j = 0; j < k; ++j) damping_gain_.col(j) *= damping_[j];

  // The free velocity change: h M^-1 f -> h (M + A)^-1 f.
  const btScalar* v = multibody_.getVelocityVector();
  for (int i = 0; i < size_; ++i) scratch_n_[i] = v[i] - v_start[i];
  for (int j = 0; j < k; ++j) scratch_k_[j] = scratch_n_[joints_[j].velocity_index];
  scratch_n_.noalias() = -GK_ * scratch_k_;
  multibody_.applyDeltaVeeMultiDof(scratch_n_.data(), 1.0);
  active_ = true;
}

void MujocoJointInertia::correct(btScalar* delta) const {
  // delta -= G K (E^T delta).
  const int k = static_cast<int>(joints_.size());
  for (int j = 0; j < k; ++j) correct_scratch_[j] = delta[joints_[j].velocity_index];
  for (int i = 0; i < size_; ++i) delta[i] -= GK_.row(i).dot(correct_scratch_);
}

bool MujocoJointInertia::solve_on_joints(const btScalar* jacobian, btScalar* delta) const {
  // A fixed base's six entries move nothing (Bullet fills them anyway).
  for (int i = multibody_.hasFixedBase() ? 6 : 0; i < size_; ++i)
    if (jacobian[i] != 0 && !is_joint_[i]) return false;
  // J^T = E c, so (M + A)^-1 J^T = (M + A)^-1 E c = H c.
  const int k = static_cast<int>(joints_.size());
  for (int j = 0; j < k; ++j) correct_scratch_[j] = jacobian[joints_[j].velocity_index];
  for (int i = 0; i < size_; ++i) delta[i] = H_.row(i).dot(correct_scratch_);
  return true;
}

void MujocoJointInertia::row_response(btMultiBody& multibody, const MujocoJointInertia* inertia,
                                      const btScalar* jacobian, btScalar* delta,
                                      btAlignedObjectArray<btScalar>& scratch_r,
                                      btAlignedObjectArray<btVector3>& scratch_v) {
  if (inertia != nullptr && inertia->solve_on_joints(jacobian, delta)) return;
  multibody.calcAccelerationDeltasMultiDof(jacobian, delta, scratch_r, scratch_v);
  if (inertia != nullptr) inertia->correct(delta);
}

void MujocoJointInertia::end_solve(const std::vector<double>& v_start) {
  const int k = static_cast<int>(joints_.size());
  // dv = v_free + the solver's impulses - v_start, then dv -> dv - H (I + B S)^-1 B E^T dv.
  const btScalar* v = multibody_.getVelocityVector();
  const btScalar* dv_solver = multibody_.getDeltaVelocityVector();
  for (int j = 0; j < k; ++j) {
    const int i = joints_[j].velocity_index;
    scratch_k_[j] = v[i] + dv_solver[i] - v_start[i];
  }
  correct_scratch_.noalias() = damping_gain_ * scratch_k_;
  scratch_n_.noalias() = -H_ * correct_scratch_;
  multibody_.applyDeltaVeeMultiDof(scratch_n_.data(), 1.0);
  active_ = false;
}

}  // namespace nsr::sim
