#include "sim/push_policy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "sim/policy_observation.h"

namespace nsr::sim {
namespace {

// World velocity of the object in metres per env step: object_velp is relative to the gripper.
Eigen::Vector3d object_velocity_per_step(const rl::GoalObservation& o) {
  return o.observation.segment<3>(14) + o.observation.segment<3>(20);
}

// Env step length (s) and the grip displacement per step of a unit action once the weld is
// moving (measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scenes: about 0.030-0.033 m
// per step for a full action).
constexpr double kEnvStep_s = 0.04;
constexpr double kTravelPerUnitAction_m = 0.03;

// Slide: the velocity (m/s) that lets the puck coast the displacement d (m) to rest. MuJoCo's
// pyramidal friction cone has its four edges along world x and y, so the friction force is
// bounded by |f_x| + |f_y| <= mu N: each velocity component along the diagonals (x +- y)/sqrt(2)
// is braked on its own, at a / sqrt(2). A puck therefore curves towards the nearer diagonal and
// is launched closer to the nearer axis than the goal: v_k = sqrt(2 (a / sqrt(2)) |d_k|).
Eigen::Vector2d launch_velocity(const Eigen::Vector2d& d, double deceleration_m_s2) {
  const Eigen::Vector2d e1 = Eigen::Vector2d(1.0, 1.0) / std::numbers::sqrt2;
  const Eigen::Vector2d e2 = Eigen::Vector2d(1.0, -1.0) / std::numbers::sqrt2;
  const double a_diagonal = deceleration_m_s2 / std::numbers::sqrt2;
  auto speed = [&](double s) {
    return std::copysign(std::sqrt(2.0 * a_diagonal * std::abs(s)), s);
  };
  return speed(d.dot(e1)) * e1 + speed(d.dot(e2)) * e2;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// PushPolicy
// ---------------------------------------------------------------------------------------------

void PushPolicy::reset() {
  pushing_ = false;
  push_command_ = 0.0;
  descending_ = false;
  done_ = false;
  integral_.setZero();
  last_target_.setConstant(1e9);
}

Eigen::Matrix3d PushPolicy::object_rotation(const Eigen::Vector3d& object_rot) {
  return (Eigen::AngleAxisd(object_rot.x(), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(object_rot.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(object_rot.z(), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

double PushPolicy::object_extent(const Eigen::Matrix3d& R_WObject, const Eigen::Vector2d& w) const {
  const Eigen::Vector3d w3(w.x(), w.y(), 0.0);
  const Params& p = params_;
  if (p.shape == Shape::kBox) {
    return p.object_half_size_m * std::abs(w3.dot(R_WObject.col(0))) +
           p.object_half_size_m * std::abs(w3.dot(R_WObject.col(1))) +
           p.object_half_height_m * std::abs(w3.dot(R_WObject.col(2)));
  }
  // Cylinder about its local z: radius across the axis, half-height along it.
  const double c = std::abs(w3.dot(R_WObject.col(2)));
  return p.object_half_size_m * std::sqrt(std::max(0.0, 1.0 - c * c)) + p.object_half_height_m * c;
}

double PushPolicy::finger_extent(const Eigen::Vector2d& w) const {
  return params_.finger_half_x_m * std::abs(w.x()) + params_.finger_half_y_m * std::abs(w.y());
}

namespace {

// The keep-out region of the grip point at push height, relative to the object centre: where
// the closed fingers would overlap the object. It is the Minkowski sum of the two footprints,
// kept as an intersection of slabs |n_k . p| <= h_k (h_k the sum of the two support values);
// with the footprints' edge normals among the n_k it is exact, otherwise a slightly larger
// convex outer bound.
class KeepOut {
 public:
  void add(const Eigen::Vector2d& n, double h) {
    if (count_ < kMax) {
      n_[count_] = n;
      h_[count_] = h;
      ++count_;
    }
  }
  bool contains(const Eigen::Vector2d& p, double margin) const {
    for (int k = 0; k < count_; ++k) {
      if (std::abs(n_[k].dot(p)) >= h_[k] + margin) return false;
    }
    return true;
  }
  // Distance from the centre to the boundary along the unit direction u.
  double exit_distance(const Eigen::Vector2d& u) const {
    double t = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count_; ++k) {
      const double c = std::abs(n_[k].dot(u));
      if (c > 1e-9) t = std::min(t, h_[k] / c);
    }
    return t;
  }
  // Whether the segment a -> b passes through the region grown by `margin` (Liang-Barsky
  // clipping against every slab).
  bool segment_hits(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double margin) const {
    double t0 = 0.0, t1 = 1.0;
    const Eigen::Vector2d d = b - a;
    for (int k = 0; k < count_; ++k) {
      const double pa = n_[k].dot(a), pd = n_[k].dot(d), h = h_[k] + margin;
      if (std::abs(pd) < 1e-12) {
        if (std::abs(pa) >= h) return false;
        continue;
      }
      double lo = (-h - pa) / pd, hi = (h - pa) / pd;
      if (lo > hi) std::swap(lo, hi);
      t0 = std::max(t0, lo);
      t1 = std::min(t1, hi);
      if (t0 > t1) return false;
    }
    return true;
  }

 private:
  static constexpr int kMax = 24;
  std::array<Eigen::Vector2d, kMax> n_;
  std::array<double, kMax> h_{};
  int count_ = 0;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// One step: the geometry, then push or travel
// ---------------------------------------------------------------------------------------------

struct PushPolicy::PushGeometry {
  Eigen::Matrix3d R_WObject;    // the object's rotation
  Eigen::Vector2d launch;       // Slide: the launch velocity (m/s; zero for Push)
  Eigen::Vector2d u;            // the push line's direction
  Eigen::Vector2d n;            // across it
  Eigen::Vector2d rel;          // grip xy relative to the object centre
  double push_z = 0.0;          // grip z while pushing
  double dz = 0.0;              // push_z - grip z
  KeepOut keep_out;             // where the fingers at push height would overlap the object
  Eigen::Vector2d contact_rel;  // grip xy, relative to the object, where the fingers touch it
  double contact = 0.0;         // centre distance of that point along the line
  double gap = 0.0;             // > 0: the grip is behind the contact point (not touching)
  double lateral = 0.0;         // the grip's distance off the push line
};

PushPolicy::PushGeometry PushPolicy::push_geometry(const rl::GoalObservation& observation,
                                                   const Eigen::Vector2d& to_goal,
                                                   double distance) const {
  const Params& p = params_;
  const Eigen::Vector3d grip = grip_position(observation);
  const Eigen::Vector3d object = object_position(observation);
  PushGeometry g;
  g.R_WObject = object_rotation(observation.observation.segment<3>(11));

  // The push line: towards the goal, or (Slide) along the velocity that lets the puck coast to
  // creep_distance_m short of it (towards the goal when it is closer than that).
  g.launch = Eigen::Vector2d::Zero();
  if (p.coast_deceleration_m_s2 > 0.0) {
    const double coast = std::max(distance - p.creep_distance_m, 0.0);
    g.launch = launch_velocity(coast / distance * to_goal, p.coast_deceleration_m_s2);
  }
  g.u = g.launch.norm() > 1e-9 ? Eigen::Vector2d(g.launch.normalized())
                               : Eigen::Vector2d(to_goal / distance);
  g.n = Eigen::Vector2d(-g.u.y(), g.u.x());
  g.rel = grip.head<2>() - object.head<2>();
  g.push_z = object.z() + p.push_height_m;
  g.dz = g.push_z - grip.z();

  // Where the fingers at push height would overlap the object.
  auto add_direction = [&](const Eigen::Vector2d& w) {
    g.keep_out.add(w, object_extent(g.R_WObject, w) + finger_extent(w));
  };
  add_direction(Eigen::Vector2d::UnitX());
  add_direction(Eigen::Vector2d::UnitY());
  if (p.shape == Shape::kBox) {
    // The edge normals of a box lying on a face: its two most horizontal axes.
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d axis = g.R_WObject.col(k).head<2>();
      if (axis.norm() > 0.3) add_direction(axis.normalized());
    }
  }
  for (int k = 0; k < 16; ++k) {
    const double angle = std::numbers::pi * k / 16.0;
    add_direction(Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  // Where the grip is when the fingers touch the object and push it along the line. A box is
  // pushed from straight behind its centre. A round puck moves along the contact normal, so a
  // flat finger face would push it along that face's normal: it is pushed with the fingers'
  // corner on the line instead (unless the line is within a few degrees of a face normal).
  if (p.shape == Shape::kBox) {
    g.contact_rel = -g.keep_out.exit_distance(-g.u) * g.u;
  } else {
    auto side = [](double c) { return std::abs(c) < 0.05 ? 0.0 : (c > 0 ? 1.0 : -1.0); };
    const Eigen::Vector2d corner(p.finger_half_x_m * side(g.u.x()),
                                 p.finger_half_y_m * side(g.u.y()));
    g.contact_rel = -object_extent(g.R_WObject, g.u) * g.u - corner;
  }
  g.contact = -g.contact_rel.dot(g.u);
  const Eigen::Vector2d offset = g.rel - g.contact_rel;
  g.gap = -offset.dot(g.u);
  g.lateral = offset.dot(g.n);
  return g;
}

Eigen::Vector4d PushPolicy::act(const rl::GoalObservation& observation) {
  require_size(observation, 23, "PushPolicy");
  const Params& p = params_;
  const Eigen::Vector3d object = object_position(observation);
  const Eigen::Vector3d goal = goal_position(observation);

  // The push line: object -> goal in the table plane. Hold once the object is there.
  const Eigen::Vector2d to_goal = goal.head<2>() - object.head<2>();
  const double distance = to_goal.norm();
  if (distance < p.done_radius_m) done_ = true;
  if (done_ && distance > p.resume_radius_m) done_ = false;
  if (done_ || distance < 1e-9) {
    pushing_ = descending_ = false;
    return Eigen::Vector4d::Zero();
  }

  // Slide: while the struck puck is still coasting, wait for it.
  if (p.coast_deceleration_m_s2 > 0.0) {
    const double speed_m_s = object_velocity_per_step(observation).head<2>().norm() / kEnvStep_s;
    if (speed_m_s > 0.05 && !pushing_) return Eigen::Vector4d::Zero();
  }

  const PushGeometry g = push_geometry(observation, to_goal, distance);
  // Start pushing from close behind the contact point, on the line, at push height; keep
  // pushing while the gripper stays behind the object and near the line.
  if (!pushing_) {
    pushing_ = std::abs(g.lateral) < p.align_tolerance_m && g.gap > -0.004 &&
               g.gap < p.standoff_margin_m + 0.02 && std::abs(g.dz) < 0.012;
  } else {
    pushing_ = std::abs(g.lateral) < p.lateral_limit_m && g.gap > -0.5 * g.contact &&
               g.gap < p.standoff_margin_m + 0.04 && std::abs(g.dz) < 0.02;
  }
  if (!pushing_) push_command_ = 0.0;
  return pushing_ ? push_action(observation, g, distance) : travel_action(observation, g);
}

Eigen::Vector4d PushPolicy::push_action(const rl::GoalObservation& observation,
                                        const PushGeometry& g, double distance) {
  const Params& p = params_;
  descending_ = false;
  integral_.setZero();
  last_target_.setConstant(1e9);
  // Grip travel still to go: to where it ends when the object sits on the goal.
  const double remaining = distance + g.gap;
  double push = std::clamp(p.push_gain * remaining, 0.0, p.push_speed_max);
  if (p.coast_deceleration_m_s2 > 0.0) {
    // Slide: creep into contact (a fast impact would bounce the puck away at an uncontrolled
    // speed), then carry the puck, speeding up, and let go once it moves fast enough to coast
    // the rest of the way (the launch speed).
    const double v_object = object_velocity_per_step(observation).head<2>().dot(g.u) / kEnvStep_s;
    const double v_needed = g.launch.norm();
    if (g.gap > 0.004 && v_object < 0.05) {
      push = p.creep_speed;
    } else if (v_object >= p.release_fraction * v_needed) {
      pushing_ = false;  // let go: stop here and wait while the puck coasts
      push_command_ = 0.0;
      return Eigen::Vector4d::Zero();
    } else {
      // Speed up gradually, so that the puck stays on the fingers instead of being kicked,
      // and never beyond the release speed.
      push = std::min({p.push_speed_max, std::max(push_command_, p.creep_speed) + p.push_ramp,
                       v_needed / p.kick_factor * kEnvStep_s / kTravelPerUnitAction_m});
    }
    push_command_ = push;
  }
  const Eigen::Vector2d xy = push * g.u - p.lateral_gain * g.lateral * g.n;
  return clipped(Eigen::Vector3d(xy.x(), xy.y(), p.travel_gain * g.dz), 0.0);
}

Eigen::Vector4d PushPolicy::travel_action(const rl::GoalObservation& observation,
                                          const PushGeometry& g) {
  const Params& p = params_;
  const Eigen::Vector3d grip = grip_position(observation);
  const Eigen::Vector3d object = object_position(observation);
  const double grip_speed = observation.observation.segment<2>(20).norm();  // m per step

  // Go to the staging point behind the contact point, at push height when the straight way
  // there stays clear of the object, above it otherwise.
  const Eigen::Vector2d staging_rel = g.contact_rel - p.standoff_margin_m * g.u;
  const Eigen::Vector2d staging = object.head<2>() + staging_rel;
  const double safe_z = object.z() + p.safe_height_m;
  const bool high = grip.z() > safe_z - 0.01;
  const double to_staging = (staging_rel - g.rel).norm();
  const bool over_object = g.keep_out.contains(g.rel, 0.002);
  // Descend over the staging point, or (near full stretch, where the arm cannot quite get there)
  // over any point close to it that is behind the object and clear of it.
  if (!descending_ && high) {
    const bool stuck_close = to_staging < 0.025 && grip_speed < 0.002 && g.rel.dot(g.u) < 0.0 &&
                             std::abs(g.lateral) < p.align_tolerance_m &&
                             !g.keep_out.contains(g.rel, 0.004);
    descending_ = to_staging < 0.01 || stuck_close;
  }
  if (descending_ && (over_object || to_staging > 0.04)) descending_ = false;

  Eigen::Vector3d target;
  if (descending_) {
    target << staging, g.push_z;
  } else if (!high && !over_object &&
             !g.keep_out.segment_hits(g.rel, staging_rel, p.clearance_margin_m)) {
    target << staging, g.push_z;  // go there at push height
  } else if (high) {
    target << staging, safe_z;  // travel above the object
  } else {
    // Rise first, moving away from the object while rising when close to it.
    target << grip.head<2>(), safe_z + 0.01;
    const double r = g.rel.norm();
    const double clear = g.contact + p.clearance_margin_m;
    if (r > 1e-9 && r < clear) target.head<2>() += (clear - r) * g.rel / r;
  }
  // PI control in xy (the integral restarts whenever the target jumps), P in z.
  if ((target.head<2>() - last_target_.head<2>()).norm() > 0.01) integral_.setZero();
  last_target_ = target;
  const Eigen::Vector2d error = target.head<2>() - grip.head<2>();
  if (error.norm() < p.integral_zone_m) integral_ += error;  // no wind-up on long moves
  const double limit = 1.0 / std::max(p.travel_integral_gain, 1e-9);
  integral_ = integral_.cwiseMax(-limit).cwiseMin(limit);
  Eigen::Vector3d command = p.travel_gain * (target - grip);
  command.head<2>() += p.travel_integral_gain * integral_;
  // Lower gently so that the arm keeps its reach while it descends.
  if (descending_) command.z() = std::max(command.z(), -p.descent_speed_max);
  return clipped(command, 0.0);
}

PushPolicy::Params slide_push_params() {
  PushPolicy::Params p;
  p.shape = PushPolicy::Shape::kCylinder;
  p.object_half_size_m = 0.025;  // puck radius
  p.object_half_height_m = 0.02;
  // Grip z above the puck centre: the puck rests 6 mm sunk into the table (centre 0.4141), and
  // 1 cm above it the fingertips (about 1.8 cm below the grip) clear the table by about 6 mm;
  // much lower they press on it, and its friction with the fingers (1) stalls the push.
  p.push_height_m = 0.01;
  p.safe_height_m = 0.05;  // the puck is 4 cm tall
  // The Push defaults' travel integral (8, 0.04 m) reach the far cubes sooner; the Slide pusher
  // was tuned with 4 and 0.02 m.
  p.travel_integral_gain = 4.0;
  p.integral_zone_m = 0.02;
  p.done_radius_m = 0.03;
  p.resume_radius_m = 0.045;
  // mu g with friction 0.1 is 0.981; 1.0 did best with the exact arm and MuJoCo's soft contacts
  // (seeds 0-399: 62.0 % against 60.5 % with 0.981; 0.99 and 1.01: 59 and 58 % over 0-199).
  p.coast_deceleration_m_s2 = 1.0;
  // A slid puck creeps on by a few cm/s to the episode's end. With the puck's MPR contacts in the
  // solve and its post-setup rocking kept by resets, 0.06 did best (seeds 0-199: 55.5 % against
  // 46.5 % with 0.04; 200-399: 54.5 % against 53.5 %; 0.05 / 0.07: 50.5 / 55.5 % over 0-199).
  p.creep_distance_m = 0.06;
  p.kick_factor = 1.2;  // the accelerating fingers kick the puck ahead
  // A round puck pushed off-centre veers away: 1 mm (seeds 0-199 / 200-399: 61 / 63 % against
  // 55.5 / 54.5 % with 3 mm and 59.5 / 57.5 % with 2 mm).
  p.align_tolerance_m = 0.001;
  p.lateral_limit_m = 0.012;
  return p;
}

}  // namespace nsr::sim
