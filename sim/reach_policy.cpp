#include "sim/reach_policy.h"

#include "sim/policy_observation.h"

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// ReachPolicy
// ---------------------------------------------------------------------------------------------

Eigen::Vector4d ReachPolicy::act(const rl::GoalObservation& observation) {
  require_size(observation, 3, "ReachPolicy");
  return clipped(kGain * (goal_position(observation) - grip_position(observation)), 0.0);
}

}  // namespace nsr::sim
