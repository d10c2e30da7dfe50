#pragma once
// The scripted policy of FetchReach (see sim/scripted_policy.h).

#include <Eigen/Core>

#include "rl/goal_env.h"
#include "sim/scripted_policy.h"

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// FetchReach: proportional control, a[0:3] = 10 (goal - grip), a[3] = 0.
// ---------------------------------------------------------------------------------------------
class ReachPolicy : public ScriptedPolicy {
 public:
  // Gain from the grip-to-goal vector (m) to the action.
  static constexpr double kGain = 10.0;
  // kGain (goal - grip), clipped; the gripper action is 0.
  Eigen::Vector4d act(const rl::GoalObservation& observation) override;
};

}  // namespace nsr::sim
