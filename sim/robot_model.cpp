#include "sim/robot_model.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <stdexcept>
#include <vector>

#include "sim/bullet_conversions.h"
#include "sim/mujoco_contact_solver.h"
#include "sim/mujoco_joint_inertia.h"
#include "sim/physics_world.h"

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// Construction and ownership
// ---------------------------------------------------------------------------------------------

RobotModel::RobotModel(PhysicsWorld& world, std::string name)
    : world_(world), name_(std::move(name)) {
  world_.add_substep_listener(this);
}

RobotModel::~RobotModel() {
  world_.remove_substep_listener(this);
  btMultiBodyDynamicsWorld& bullet = world_.bullet_world();
  for (btMultiBodyConstraint* constraint : constraints_) {
    world_.remove_multibody_constraint(constraint);
    delete constraint;
  }
  for (btMultiBodyLinkCollider* collider : colliders_) {
    world_.forget_collision_object(collider);
    bullet.removeCollisionObject(collider);
    delete collider;
  }
  if (multibody_ != nullptr) {
    bullet.removeMultiBody(multibody_);
    delete multibody_;
  }
}

void RobotModel::set_multibody(btMultiBody* multibody) {
  multibody_ = multibody;
  world_.bullet_world().addMultiBody(multibody_);
  const int n_dofs = 6 + multibody_->getNumDofs();
  jacobian_.resize(n_dofs, 0.0);
  scratch_r_.resize(2 * n_dofs + 6);
  scratch_v_.resize(multibody_->getNumLinks() + 1);
  scratch_m_.resize(multibody_->getNumLinks() + 1);
}

void RobotModel::set_base_transform(const btTransform& X_WBase) {
  base_transform_ = X_WBase;
  multibody_->setBaseWorldTransform(X_WBase);
}

void RobotModel::add_collider(btMultiBodyLinkCollider* collider, int bullet_link) {
  colliders_.push_back(collider);
  collider_by_link_[bullet_link] = collider;
}

void RobotModel::add_constraint(btMultiBodyConstraint* constraint) {
  constraints_.push_back(constraint);
  world_.add_multibody_constraint(constraint);
}

void RobotModel::add_joint(JointInfo joint) {
  joint_by_name_[joint.name] = static_cast<int>(joints_.size());
  joints_.push_back(std::move(joint));
}

void RobotModel::add_frame(FrameInfo frame) {
  frame_by_name_[frame.name] = static_cast<int>(frames_.size());
  frames_.push_back(std::move(frame));
}

void RobotModel::add_visual(VisualInfo visual) { visuals_.push_back(std::move(visual)); }

// ---------------------------------------------------------------------------------------------
// Lookup
// ---------------------------------------------------------------------------------------------

int RobotModel::joint_index(const std::string& joint_name) const {
  auto found = joint_by_name_.find(joint_name);
  if (found == joint_by_name_.end())
    throw std::out_of_range("robot '" + name_ + "' has no moving joint '" + joint_name + "'");
  return found->second;
}

int RobotModel::frame_index(const std::string& frame_name) const {
  auto found = frame_by_name_.find(frame_name);
  if (found == frame_by_name_.end())
    throw std::out_of_range("robot '" + name_ + "' has no link '" + frame_name + "'");
  return found->second;
}

bool RobotModel::has_frame(const std::string& frame_name) const {
  return frame_by_name_.count(frame_name) > 0;
}

const btMultiBodyLinkCollider* RobotModel::collider_of_frame(int frame) const {
  auto found = collider_by_link_.find(frames_.at(frame).bullet_link);
  return found == collider_by_link_.end() ? nullptr : found->second;
}

// ---------------------------------------------------------------------------------------------
// Joint state
// ---------------------------------------------------------------------------------------------

double RobotModel::joint_position(int joint) const {
  return multibody_->getJointPos(joints_[joint].bullet_link);
}

double RobotModel::joint_velocity(int joint) const {
  return multibody_->getJointVel(joints_[joint].bullet_link);
}

void RobotModel::set_joint_position(int joint, double q) {
  multibody_->setJointPos(joints_[joint].bullet_link, q);
}

void RobotModel::set_joint_velocity(int joint, double qdot) {
  multibody_->setJointVel(joints_[joint].bullet_link, qdot);
}

JointState RobotModel::joint_state() const {
  JointState state;
  for (int j = 0; j < static_cast<int>(joints_.size()); ++j) {
    state.positions.push_back(joint_position(j));
    state.velocities.push_back(joint_velocity(j));
  }
  return state;
}

void RobotModel::set_joint_state(const JointState& state) {
  if (state.positions.size() != joints_.size() || state.velocities.size() != joints_.size())
    throw std::invalid_argument("robot '" + name_ + "': joint state has the wrong size");
  // The fixed base back where it was built, at rest: a diverged solve can leave NaN there too
  // (a NaN impulse times the fixed base's zero Jacobian entries).
  multibody_->setBaseWorldTransform(base_transform_);
  multibody_->setBaseVel(btVector3(0, 0, 0));
  multibody_->setBaseOmega(btVector3(0, 0, 0));
  for (int j = 0; j < static_cast<int>(joints_.size()); ++j) {
    set_joint_position(j, state.positions[j]);
    set_joint_velocity(j, state.velocities[j]);
  }
  update_kinematics();
}

void clear_applied_impulses(btMultiBodyConstraint& constraint) {
  for (int row = 0; row < constraint.getNumRows(); ++row)
    constraint.internalSetAppliedImpulse(row, 0.0);
}

void RobotModel::clear_warm_start() {
  for (btMultiBodyConstraint* constraint : constraints_) clear_applied_impulses(*constraint);
}

void RobotModel::update_kinematics() {
  multibody_->forwardKinematics(world_to_local_, local_origin_);
  multibody_->updateCollisionObjectWorldTransforms(world_to_local_, local_origin_);
}

void RobotModel::project_joint_limits() {
  for (const JointInfo& joint : joints_) {
    if (!joint.has_limits || joint.soft_limits) continue;
    const double q = multibody_->getJointPos(joint.bullet_link);
    const double qdot = multibody_->getJointVel(joint.bullet_link);
    if (q < joint.lower) {
      multibody_->setJointPos(joint.bullet_link, joint.lower);
      if (qdot < 0) multibody_->setJointVel(joint.bullet_link, 0.0);
    } else if (q > joint.upper) {
      multibody_->setJointPos(joint.bullet_link, joint.upper);
      if (qdot > 0) multibody_->setJointVel(joint.bullet_link, 0.0);
    }
  }
}

void RobotModel::after_substep() {
  project_joint_limits();
  update_kinematics();
}

// ---------------------------------------------------------------------------------------------
// Kinematics
// ---------------------------------------------------------------------------------------------

Eigen::Isometry3d RobotModel::X_WF(int frame) const {
  const FrameInfo& info = frames_[frame];
  const btTransform X_WI = info.bullet_link < 0
                               ? multibody_->getBaseWorldTransform()
                               : multibody_->getLink(info.bullet_link).m_cachedWorldTransform;
  return to_eigen(X_WI) * info.X_IF;
}

double RobotModel::project_velocity(int bullet_link, const Eigen::Vector3d& p_WP,
                                    const btVector3& angular, const btVector3& linear) const {
  if (bullet_link < 0) return 0.0;  // the fixed base does not move
  multibody_->fillConstraintJacobianMultiDof(bullet_link, to_bullet(p_WP), angular, linear,
                                             &jacobian_[0], scratch_r_, scratch_v_, scratch_m_);
  const btScalar* qdot = multibody_->getVelocityVector();
  double sum = 0.0;
  for (int i = 0; i < jacobian_.size(); ++i) sum += jacobian_[i] * qdot[i];
  return sum;
}

Eigen::Vector3d RobotModel::point_velocity_W(int frame, const Eigen::Vector3d& p_WP) const {
  const int link = frames_[frame].bullet_link;
  const btVector3 zero(0, 0, 0);
  return {project_velocity(link, p_WP, zero, btVector3(1, 0, 0)),
          project_velocity(link, p_WP, zero, btVector3(0, 1, 0)),
          project_velocity(link, p_WP, zero, btVector3(0, 0, 1))};
}

Eigen::Vector3d RobotModel::angular_velocity_W(int frame) const {
  const int link = frames_[frame].bullet_link;
  const btVector3 zero(0, 0, 0);
  const Eigen::Vector3d p = Eigen::Vector3d::Zero();
  return {project_velocity(link, p, btVector3(1, 0, 0), zero),
          project_velocity(link, p, btVector3(0, 1, 0), zero),
          project_velocity(link, p, btVector3(0, 0, 1), zero)};
}

void RobotModel::inverse_mass_times(const btScalar* force, btScalar* result) {
  // Bullet's M^-1 needs the articulated inertias, which a forward-dynamics pass of zero length
  // computes without changing the state.
  btMultiBody& body = *multibody_;
  // During a solve with MuJoCo's joint inertia: its (M + A)^-1.
  if (const MujocoJointInertia* inertia = world_.contact_solver().active_joint_inertia(&body)) {
    inertia->solve(force, result);
    return;
  }
  body.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r_, scratch_v_, scratch_m_,
                                                            false, false, false);
  body.calcAccelerationDeltasMultiDof(force, result, scratch_r_, scratch_v_);
}

Eigen::Vector2d RobotModel::mujoco_inverse_weight(int bullet_link, const Eigen::Vector3d& p_WP) {
  btMultiBody& body = *multibody_;
  const int n = body.getNumDofs() + 6;
  std::vector<btScalar> jacobian(n), delta(n);
  const btVector3 zero(0, 0, 0);
  const btVector3 p = to_bullet(p_WP);
  Eigen::Vector2d weight = Eigen::Vector2d::Zero();
  for (int row = 0; row < 6; ++row) {
    const btVector3 direction(row % 3 == 0, row % 3 == 1, row % 3 == 2);
    body.fillConstraintJacobianMultiDof(bullet_link, p, row >= 3 ? direction : zero,
                                        row >= 3 ? zero : direction, jacobian.data(), scratch_r_,
                                        scratch_v_, scratch_m_);
    inverse_mass_times(jacobian.data(), delta.data());
    for (int i = 0; i < n; ++i) weight[row / 3] += jacobian[i] * delta[i] / 3.0;
  }
  return weight;
}

double RobotModel::mujoco_dof_inverse_weight(int joint) {
  const int n = multibody_->getNumDofs() + 6;
  const int index = joints_.at(joint).velocity_index;
  std::vector<btScalar> force(n, 0.0), delta(n);
  force[index] = 1.0;
  inverse_mass_times(force.data(), delta.data());
  return delta[index];
}

}  // namespace nsr::sim
