#include "sim/multibody_world.h"

#include <algorithm>

#include "sim/mujoco_joint_inertia.h"

namespace nsr::sim {

void MultiBodyWorld::predictUnconstraintMotion(btScalar timeStep) {
  btDiscreteDynamicsWorld::predictUnconstraintMotion(timeStep);
}

void MultiBodyWorld::solveExternalForces(btContactSolverInfo& solverInfo) {
  if (free_motions_.empty()) {
    btMultiBodyDynamicsWorld::solveExternalForces(solverInfo);
    return;
  }
  // Bullet's pass (with its set-up of the substep's constraints) over the other multibodies:
  // ours are out of its list for the call, in the same order as before after it.
  const auto stepped_here = [&](const btMultiBody* multibody) {
    return std::any_of(
        free_motions_.begin(), free_motions_.end(),
        [&](const MujocoJointInertia* inertia) { return &inertia->multibody() == multibody; });
  };
  all_multibodies_ = m_multiBodies;
  m_multiBodies.resize(0);
  for (int i = 0; i < all_multibodies_.size(); ++i)
    if (!stepped_here(all_multibodies_[i])) m_multiBodies.push_back(all_multibodies_[i]);
  btMultiBodyDynamicsWorld::solveExternalForces(solverInfo);
  m_multiBodies = all_multibodies_;
  // Ours: the links' world poses (as Bullet's pass starts with), then MuJoCo's free motion
  // (gravity is among the applied link forces: Bullet's applyGravity, before this pass).
  for (MujocoJointInertia* inertia : free_motions_) {
    inertia->multibody().forwardKinematics(m_scratch_world_to_local, m_scratch_local_origin);
    inertia->step_free_motion(solverInfo.m_timeStep);
  }
}

void MultiBodyWorld::add_free_motion(MujocoJointInertia* inertia) {
  free_motions_.push_back(inertia);
}

void MultiBodyWorld::remove_free_motion(const MujocoJointInertia* inertia) {
  std::erase(free_motions_, inertia);
}

}  // namespace nsr::sim
