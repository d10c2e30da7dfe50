#pragma once
// What the scripted policies share: slices of the goal observation (Gymnasium-Robotics' FetchEnv
// layout; the layout is listed in sim/scripted_policy.h), the size check and the action clipping.

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "rl/goal_env.h"

namespace nsr::sim {

// Observation slices (Gymnasium-Robotics' FetchEnv layout).
// The grip position, observation 0:3 (all tasks).
inline Eigen::Vector3d grip_position(const rl::GoalObservation& o) {
  return o.observation.segment<3>(0);
}
// The object position, observation 3:6 (object tasks).
inline Eigen::Vector3d object_position(const rl::GoalObservation& o) {
  return o.observation.segment<3>(3);
}
// The goal position, desired_goal 0:3.
inline Eigen::Vector3d goal_position(const rl::GoalObservation& o) {
  return o.desired_goal.head<3>();
}

// Throws std::invalid_argument (naming `who`) unless the observation has at least
// observation_size entries and the goal at least 3.
inline void require_size(const rl::GoalObservation& o, Eigen::Index observation_size,
                         const char* who) {
  if (o.observation.size() < observation_size || o.desired_goal.size() < 3) {
    throw std::invalid_argument(std::string(who) + ": observation of size " +
                                std::to_string(o.observation.size()) + " (need " +
                                std::to_string(observation_size) + ") or goal of size " +
                                std::to_string(o.desired_goal.size()) + " (need 3)");
  }
}

// The action (xyz, gripper) with each component clipped to [-1, 1].
inline Eigen::Vector4d clipped(const Eigen::Vector3d& xyz, double gripper) {
  Eigen::Vector4d a;
  a << xyz, gripper;
  return a.cwiseMax(-1.0).cwiseMin(1.0);
}

}  // namespace nsr::sim
