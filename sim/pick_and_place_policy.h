#pragma once
// The scripted policy of FetchPickAndPlace (see sim/scripted_policy.h).

#include <Eigen/Core>

#include "rl/goal_env.h"
#include "sim/scripted_policy.h"

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// FetchPickAndPlace: the OpenAI demonstration script (openai/baselines,
// her/experiment/data_generation/fetch_data_generation.py), phases in order and never going back:
//   1. approach: a[0:3] = 6 (object_rel_pos + (0, 0, 0.03)), a[3] = +0.05, until that vector
//      is shorter than 0.005;
//   2. descend and grasp: a[0:3] = 6 object_rel_pos, a[3] = -0.005, until |object_rel_pos| <
//      0.005;
//   3. carry: a[0:3] = 6 (goal - object_pos), a[3] = -0.005, until |goal - object_pos| < 0.01;
//   4. hold: a[0:3] = 0, a[3] = -0.005.
// A phase whose end condition already holds is left in the same step (as the script's while
// loops do), so one observation can pass through several phases.
// ---------------------------------------------------------------------------------------------
class PickAndPlacePolicy : public ScriptedPolicy {
 public:
  // The script's phases, in order.
  enum class Phase { kApproach, kGrasp, kCarry, kHold };
  // Gain from the position error (m) to the action.
  static constexpr double kGain = 6.0;
  // Approach: height of the point above the object that the grip goes to first.
  static constexpr double kApproachHeight_m = 0.03;
  // Approach ends this close to the point above the object.
  static constexpr double kApproachTolerance_m = 0.005;
  // Grasp ends this close to the object.
  static constexpr double kGraspTolerance_m = 0.005;
  // Carry ends with the object this close to the goal.
  static constexpr double kCarryTolerance_m = 0.01;
  // Gripper action while approaching (open).
  static constexpr double kOpenAction = 0.05;
  // Gripper action from the grasp on (close).
  static constexpr double kCloseAction = -0.005;

  // Back to the approach phase.
  void reset() override { phase_ = Phase::kApproach; }
  // Advances the phase as far as the observation allows and returns that phase's action.
  Eigen::Vector4d act(const rl::GoalObservation& observation) override;
  // The current phase.
  Phase phase() const { return phase_; }

 private:
  Phase phase_ = Phase::kApproach;  // the current phase
};

}  // namespace nsr::sim
