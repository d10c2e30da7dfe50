#pragma once
// Scripted controllers for the Fetch tasks: each maps the current goal observation (the layout
// of fetch-tasks.md section 3) to a 4-D action in [-1, 1]. They serve as baselines, as
// demonstrations and as end-to-end checks that the tasks are solvable in this simulator.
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

// ---------------------------------------------------------------------------------------------
// FetchReach: proportional control, a[0:3] = 10 (goal - grip), a[3] = 0.
// ---------------------------------------------------------------------------------------------
class ReachPolicy : public ScriptedPolicy {
 public:
  static constexpr double kGain = 10.0;
  Eigen::Vector4d act(const rl::GoalObservation& observation) override;
};

// ---------------------------------------------------------------------------------------------
// FetchPickAndPlace: the OpenAI demonstration script (reference-numbers.md section 6), phases
// in order and never going back:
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
  enum class Phase { kApproach, kGrasp, kCarry, kHold };
  static constexpr double kGain = 6.0;
  static constexpr double kApproachHeight_m = 0.03;
  static constexpr double kApproachTolerance_m = 0.005;
  static constexpr double kGraspTolerance_m = 0.005;
  static constexpr double kCarryTolerance_m = 0.01;
  static constexpr double kOpenAction = 0.05;
  static constexpr double kCloseAction = -0.005;

  void reset() override { phase_ = Phase::kApproach; }
  Eigen::Vector4d act(const rl::GoalObservation& observation) override;
  Phase phase() const { return phase_; }

 private:
  Phase phase_ = Phase::kApproach;
};

// ---------------------------------------------------------------------------------------------
// FetchPush (blocked gripper): a re-planning pusher. Every step it takes the line from the
// object's current position to the goal and
//   - pushes along it (with a sideways correction that keeps the gripper on the line) when the
//     gripper is close behind the object, on the line and at push height;
//   - otherwise goes to the staging point behind the object (on the far side from the goal, at
//     push height): straight there at push height when that way stays clear of the object,
//     else up to a travel height above it, across, and down;
//   - holds still once the object is within done_radius_m of the goal.
// Contact geometry: the keep-out region of the grip point (where the closed fingers would
// overlap the object) is the Minkowski sum of the object's footprint at its current rotation
// (object_rot) and the fingers' footprint. A box is pushed from straight behind its centre; a
// round puck with the fingers' corner on the line, because a flat face would push it along the
// face normal. Pushing stops, and the gripper backs off to the staging point, when the object
// drifts off the line: hysteresis between align_tolerance_m (to start) and lateral_limit_m.
// Near full stretch (objects at the far edge of the Push range) the arm reaches a point a few
// cm away only with a full action: travel is PI-controlled, and the gripper also descends over
// a point close to the staging point when it stalls there clear of the object.
//
// FetchSlide (slide_push_params): the arm cannot follow the puck to the far goals, so the
// pusher creeps into contact, carries the puck while speeding up gradually (a fast impact kicks
// it away uncontrolled), lets go once the puck moves fast enough to coast to the goal
// (v = sqrt(2 a d)), and waits while it slides; if it stops short or overshoots, it tries again.
// ---------------------------------------------------------------------------------------------
class PushPolicy : public ScriptedPolicy {
 public:
  enum class Shape { kBox, kCylinder };
  struct Params {
    Shape shape = Shape::kBox;
    double object_half_size_m = 0.025;    // the cube's half-size / the puck's radius
    double object_half_height_m = 0.025;  // the cube's half-size / the puck's half-height
    double finger_half_x_m = 0.0135;      // closed fingers' footprint: half-extents along world
    double finger_half_y_m = 0.015;       // x and y (the gripper's fixed orientation)
    double standoff_margin_m = 0.006;     // gap between fingers and object at the staging point
    double push_height_m = -0.004;        // grip z relative to the object centre while pushing
    double clearance_margin_m = 0.008;    // extra distance kept when travelling at push height
    double safe_height_m = 0.055;         // travel height above the object centre
    double align_tolerance_m = 0.008;     // lateral error to start pushing
    double lateral_limit_m = 0.02;        // lateral error at which pushing is abandoned
    double done_radius_m = 0.02;          // object this close to the goal: hold
    double resume_radius_m = 0.035;       // ... and resume only when it drifts this far away
    double travel_gain = 20.0;            // P gain towards staging points
    double travel_integral_gain = 4.0;    // I gain: near full stretch the arm needs a full
                                          // action to reach a point a few cm away
    double integral_zone_m = 0.02;        // ... integrated only this close to the target
    double descent_speed_max = 0.5;       // action bound when lowering onto the staging point
    double push_gain = 8.0;               // P gain on the remaining push distance
    double push_speed_max = 1.0;          // action bound along the push line
    double lateral_gain = 6.0;            // sideways correction while pushing
    // Slide: the puck's deceleration while coasting (m/s^2) in v = sqrt(2 a d); 0 disables the
    // carry-and-release behaviour (Push).
    double coast_deceleration_m_s2 = 0.0;
    double creep_speed = 0.25;       // Slide: action along the line until contact
    double release_fraction = 0.95;  // Slide: let go at this fraction of the needed speed
    double push_ramp = 0.2;          // Slide: action increase per step while carrying
    double kick_factor = 1.0;        // Slide: puck speed / gripper speed when carried
  };

  PushPolicy() : PushPolicy(Params{}) {}
  explicit PushPolicy(const Params& params) : params_(params) {}
  void reset() override;
  Eigen::Vector4d act(const rl::GoalObservation& observation) override;
  const Params& params() const { return params_; }
  bool pushing() const { return pushing_; }

  // The object's rotation from the observation's object_rot: MuJoCo's mat2euler angles, whose
  // inverse is R = Rx(x) Ry(y) Rz(z).
  static Eigen::Matrix3d object_rotation(const Eigen::Vector3d& object_rot);
  // Half-extent of the object at rotation R_WObject along the horizontal unit direction `w`.
  double object_extent(const Eigen::Matrix3d& R_WObject, const Eigen::Vector2d& w) const;
  // Half-extent of the closed fingers along `w`.
  double finger_extent(const Eigen::Vector2d& w) const;

 private:
  Params params_;
  bool pushing_ = false;
  bool descending_ = false;    // lowering the gripper onto the staging point
  double push_command_ = 0.0;  // Slide: the last action along the line while carrying
  bool done_ = false;
  // Integral of the travel error (xy) and the travel target it belongs to.
  Eigen::Vector2d integral_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d last_target_ = Eigen::Vector3d::Constant(1e9);
};

// The parameters of the pusher for FetchSlide: a puck, released to coast on the low-friction
// table (tuned on this simulator: about 50 % final-step success over seeds 0..99).
PushPolicy::Params slide_push_params();

// The scripted policy of a task: Reach -> ReachPolicy, Push -> PushPolicy, PickAndPlace ->
// PickAndPlacePolicy, Slide -> PushPolicy(slide_push_params()).
std::unique_ptr<ScriptedPolicy> make_scripted_policy(FetchTaskKind kind);

}  // namespace nsr::sim
