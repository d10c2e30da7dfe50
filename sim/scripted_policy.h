#pragma once
// Scripted controllers for the Fetch tasks: each maps the current goal observation (the layout
// of Gymnasium-Robotics' FetchEnv observation) to a 4-D action in [-1, 1]. They serve as baselines,
// as demonstrations and as end-to-end checks that the tasks are solvable in this simulator. The
// policies: ReachPolicy (sim/reach_policy.h), PickAndPlacePolicy (sim/pick_and_place_policy.h) and
// PushPolicy (sim/push_policy.h, Push and Slide); the observation slices they read are in
// sim/policy_observation.h.
//
// Observation layout read here:
//   object tasks (25-D): grip_pos 0:3, object_pos 3:6, object_rel_pos 6:9, gripper_state 9:11,
//                        object_rot 11:14, object_velp 14:17 (relative to the gripper, per step),
//                        object_velr 17:20, grip_velp 20:23 (per step), gripper_vel 23:25;
//   Reach (10-D):        grip_pos 0:3, gripper_state 3:5, grip_velp 5:8, gripper_vel 8:10.

#include <Eigen/Core>
#include <memory>

#include "rl/goal_env.h"
#include "sim/fetch_task.h"

namespace nsr::sim {

// A policy that acts from the current observation alone (plus its own episode state).
class ScriptedPolicy {
 public:
  virtual ~ScriptedPolicy() = default;
  // Forgets the episode state; call after every env reset.
  virtual void reset() {}
  // The action for the current observation, each component in [-1, 1].
  virtual Eigen::Vector4d act(const rl::GoalObservation& observation) = 0;
};

// The scripted policy of a task: Reach -> ReachPolicy, Push -> PushPolicy, PickAndPlace ->
// PickAndPlacePolicy, Slide -> PushPolicy(slide_push_params()).
std::unique_ptr<ScriptedPolicy> make_scripted_policy(FetchTaskKind kind);

}  // namespace nsr::sim
