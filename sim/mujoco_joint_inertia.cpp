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
    if (!(joint.armature > 0) || joint.damping < 0)
      throw std::invalid_argument("MujocoJointInertia: armature must be > 0 and damping >= 0");
  }
  G_.resize(size_, k);
  GK_.resize(size_, k);
  H_.resize(size_, k);
  damping_gain_.resize(k, k);
  scratch_kk_.resize(k, k);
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
  // K = (A^-1 + E^T G)^-1, then G K and H = (M + A)^-1 E = G - G K E^T G.
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) scratch_kk_(i, j) = G_(joints_[i].velocity_index, j);
  Eigen::MatrixXd EtG = scratch_kk_;
  for (int i = 0; i < k; ++i) scratch_kk_(i, i) += 1.0 / joints_[i].armature;
  GK_.noalias() = G_ * scratch_kk_.inverse();
  H_ = G_;
  H_.noalias() -= GK_ * EtG;
  // The implicit damping's gain (I + B S)^-1 B, S = E^T H, B = h D.
  Eigen::MatrixXd BS(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      BS(i, j) = timestep_s_ * joints_[i].damping * H_(joints_[i].velocity_index, j);
  Eigen::MatrixXd I_BS = Eigen::MatrixXd::Identity(k, k) + BS;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i) B(i, i) = timestep_s_ * joints_[i].damping;
  damping_gain_ = I_BS.partialPivLu().solve(B);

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

double MujocoJointInertia::corrected_inverse_mass(const btScalar* jacobian,
                                                  const btScalar* delta) const {
  // J P delta = J delta - (J G K) (E^T delta).
  double result = 0.0;
  for (int i = 0; i < size_; ++i) result += jacobian[i] * delta[i];
  for (int j = 0; j < static_cast<int>(joints_.size()); ++j) {
    double jgk = 0.0;
    for (int i = 0; i < size_; ++i) jgk += jacobian[i] * GK_(i, j);
    result -= jgk * delta[joints_[j].velocity_index];
  }
  return result;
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
  const Eigen::VectorXd z = damping_gain_ * scratch_k_;
  scratch_n_.noalias() = -H_ * z;
  multibody_.applyDeltaVeeMultiDof(scratch_n_.data(), 1.0);
  active_ = false;
}

}  // namespace nsr::sim
