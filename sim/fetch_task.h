#pragma once
// The parameters of the four Fetch tasks (Gymnasium-Robotics reach.py, push.py,
// pick_and_place.py, slide.py) and their ids.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace nsr::sim {

// Which of the four tasks.
enum class FetchTaskKind { kReach, kPush, kPickAndPlace, kSlide };

// Everything that differs between the tasks.
struct FetchTaskConfig {
  std::string id;  // "FetchPush", "FetchPushDense", ...
  FetchTaskKind kind = FetchTaskKind::kPush;
  bool has_object = true;
  bool block_gripper = true;
  double gripper_extra_height_m = 0.0;
  bool target_in_the_air = false;  // PickAndPlace: half the goals up to 0.45 m up
  Eigen::Vector3d target_offset = Eigen::Vector3d::Zero();
  double object_range_m = 0.15;        // object xy: initial grip xy + U(-r, r)^2
  double target_range_m = 0.15;        // goal: initial grip + U(-r, r)^3 (+ offset)
  double distance_threshold_m = 0.05;  // success when ||achieved - desired|| < this
  bool dense_reward = false;           // reward -d instead of -(d > threshold)
  int max_episode_steps = 50;
  Eigen::Vector3d p_WBase{0.6919, 0.7441, 0.0};  // 0.2869 + slide0, 0.2641 + slide1
  // FetchRobotOptions::exact_mujoco_joints.
  bool exact_mujoco_joints = true;
  // WorldSettings::skip_apart_pairs (the same results bit for bit either way).
  bool skip_apart_pairs = true;
  // WorldSettings::newton_solver (with exact_mujoco_joints; the approximation is always solved by
  // sequential impulses).
  bool newton_solver = true;

  // The configuration of a task id: FetchReach, FetchPush, FetchPickAndPlace, FetchSlide, each
  // optionally with the suffix "Dense". Throws std::invalid_argument naming the id otherwise.
  static FetchTaskConfig from_id(const std::string& id);
  // The ids from_id() accepts.
  static std::vector<std::string> ids();
};

}  // namespace nsr::sim
