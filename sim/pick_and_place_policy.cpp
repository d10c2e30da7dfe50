#include "sim/pick_and_place_policy.h"

#include "sim/policy_observation.h"

namespace nsr::sim {
namespace {

// The object relative to the grip, observation 6:9 (Gymnasium-Robotics' FetchEnv observation
// layout).
Eigen::Vector3d object_relative_position(const rl::GoalObservation& o) {
  return o.observation.segment<3>(6);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// PickAndPlacePolicy
// ---------------------------------------------------------------------------------------------

Eigen::Vector4d PickAndPlacePolicy::act(const rl::GoalObservation& observation) {
  require_size(observation, 9, "PickAndPlacePolicy");
  const Eigen::Vector3d rel = object_relative_position(observation);
  const Eigen::Vector3d above = rel + Eigen::Vector3d(0.0, 0.0, kApproachHeight_m);
  const Eigen::Vector3d to_goal = goal_position(observation) - object_position(observation);

  // The script's consecutive while loops: a phase whose condition no longer holds falls
  // through to the next one with the same observation.
  if (phase_ == Phase::kApproach && above.norm() < kApproachTolerance_m) phase_ = Phase::kGrasp;
  if (phase_ == Phase::kGrasp && rel.norm() < kGraspTolerance_m) phase_ = Phase::kCarry;
  if (phase_ == Phase::kCarry && to_goal.norm() < kCarryTolerance_m) phase_ = Phase::kHold;

  switch (phase_) {
    case Phase::kApproach:
      return clipped(kGain * above, kOpenAction);
    case Phase::kGrasp:
      return clipped(kGain * rel, kCloseAction);
    case Phase::kCarry:
      return clipped(kGain * to_goal, kCloseAction);
    case Phase::kHold:
      break;
  }
  return clipped(Eigen::Vector3d::Zero(), kCloseAction);
}

}  // namespace nsr::sim
