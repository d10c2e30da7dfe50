#pragma once
// The scripted pusher of FetchPush and FetchSlide (see sim/scripted_policy.h).

#include <Eigen/Core>

#include "rl/goal_env.h"
#include "sim/scripted_policy.h"

namespace nsr::sim {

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
// it away uncontrolled), lets go once the puck moves fast enough to coast to the goal, and waits
// while it slides; if it stops short or overshoots, it tries again. The table's friction is
// MuJoCo's pyramidal cone, which brakes the velocity along the two diagonals of the table
// independently: the puck curves towards the nearer diagonal, so it is pushed along the launch
// velocity that coasts it to the goal on that curve, not along the line to the goal.
// ---------------------------------------------------------------------------------------------
class PushPolicy : public ScriptedPolicy {
 public:
  // The object's shape: a box (the Push cube) or an upright cylinder (the Slide puck).
  enum class Shape { kBox, kCylinder };
  // The object's geometry and the pusher's tuning (defaults: the Push cube).
  struct Params {
    Shape shape = Shape::kBox;            // the object's shape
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
    double travel_integral_gain = 8.0;    // I gain: near full stretch the arm needs a full
                                          // action to reach a point a few cm away
    double integral_zone_m = 0.04;        // ... integrated only this close to the target
    double descent_speed_max = 0.5;       // action bound when lowering onto the staging point
    double push_gain = 8.0;               // P gain on the remaining push distance
    double push_speed_max = 1.0;          // action bound along the push line
    double lateral_gain = 6.0;            // sideways correction while pushing
    // Slide: the puck's deceleration mu g while coasting (m/s^2), braking the velocity along
    // each diagonal of the table at a / sqrt(2) (MuJoCo's pyramidal friction cone, see
    // push_policy.cpp); 0 disables the carry-and-release behaviour (Push).
    double coast_deceleration_m_s2 = 0.0;
    // Slide: the puck creeps on after it has slid to a stop (it rocks on its rim): the launch aims
    // this much short of the goal.
    double creep_distance_m = 0.0;
    double creep_speed = 0.25;       // Slide: action along the line until contact
    double release_fraction = 0.95;  // Slide: let go at this fraction of the needed speed
    double push_ramp = 0.2;          // Slide: action increase per step while carrying
    double kick_factor = 1.0;        // Slide: puck speed / gripper speed when carried
  };

  // The pusher of FetchPush (default Params).
  PushPolicy() : PushPolicy(Params{}) {}
  // A pusher with the given parameters (e.g. slide_push_params()).
  explicit PushPolicy(const Params& params) : params_(params) {}
  // Clears the push, descent, done and integral state.
  void reset() override;
  // Re-plans from the observation: push, travel to the staging point, or hold.
  Eigen::Vector4d act(const rl::GoalObservation& observation) override;
  // The parameters it was made with.
  const Params& params() const { return params_; }
  // Whether the last act() pushed along the line.
  bool pushing() const { return pushing_; }

  // The object's rotation from the observation's object_rot: MuJoCo's mat2euler angles, whose
  // inverse is R = Rx(x) Ry(y) Rz(z).
  static Eigen::Matrix3d object_rotation(const Eigen::Vector3d& object_rot);
  // Half-extent of the object at rotation R_WObject along the horizontal unit direction `w`.
  double object_extent(const Eigen::Matrix3d& R_WObject, const Eigen::Vector2d& w) const;
  // Half-extent of the closed fingers along `w`.
  double finger_extent(const Eigen::Vector2d& w) const;

 private:
  // One step's push geometry: the push line, the keep-out region, where the fingers meet the
  // object and where the grip is relative to that (defined in push_policy.cpp).
  struct PushGeometry;
  // The geometry of this step for the object -> goal line `to_goal` (of length `distance`).
  PushGeometry push_geometry(const rl::GoalObservation& observation, const Eigen::Vector2d& to_goal,
                             double distance) const;
  // The action while pushing along the line (Slide: creep into contact, carry, let go); clears
  // pushing_ when it lets go.
  Eigen::Vector4d push_action(const rl::GoalObservation& observation, const PushGeometry& g,
                              double distance);
  // The action towards the staging point behind the contact point: at push height where the
  // way is clear, else over the object, then down (PI in xy, P in z).
  Eigen::Vector4d travel_action(const rl::GoalObservation& observation, const PushGeometry& g);

  Params params_;              // geometry and tuning
  bool pushing_ = false;       // pushing along the line (else travelling)
  bool descending_ = false;    // lowering the gripper onto the staging point
  double push_command_ = 0.0;  // Slide: the last action along the line while carrying
  bool done_ = false;          // object within done_radius_m: holding until resume_radius_m
  // Integral of the travel error (xy) and the travel target it belongs to.
  Eigen::Vector2d integral_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d last_target_ = Eigen::Vector3d::Constant(1e9);
};

// The parameters of the pusher for FetchSlide: a puck, released to coast on the low-friction
// table (tuned on this simulator: about 60 % final-step success: 60.5 % over seeds 0..199, 63.5 %
// over 200..399; goals that need a launch faster than about 0.9 m/s are out of the arm's reach).
PushPolicy::Params slide_push_params();

}  // namespace nsr::sim
