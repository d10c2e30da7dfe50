#include "sim/fetch_task.h"

#include <stdexcept>

namespace nsr::sim {

FetchTaskConfig FetchTaskConfig::from_id(const std::string& id) {
  const std::string dense_suffix = "Dense";
  const bool dense =
      id.size() > dense_suffix.size() &&
      id.compare(id.size() - dense_suffix.size(), dense_suffix.size(), dense_suffix) == 0;
  const std::string base = dense ? id.substr(0, id.size() - dense_suffix.size()) : id;

  // Per-task parameters (Gymnasium-Robotics' reach.py, push.py, pick_and_place.py, slide.py);
  // base = (0.2869 + slide0, 0.2641 + slide1, 0).
  FetchTaskConfig config;
  config.id = id;
  config.dense_reward = dense;
  if (base == "FetchReach") {
    config.kind = FetchTaskKind::kReach;
    config.has_object = false;
    config.block_gripper = true;
    config.gripper_extra_height_m = 0.2;
    config.target_in_the_air = true;
    config.p_WBase = {0.2869 + 0.4049, 0.7441, 0.0};
  } else if (base == "FetchPush") {
    config.kind = FetchTaskKind::kPush;
    config.block_gripper = true;
    config.gripper_extra_height_m = 0.0;
  } else if (base == "FetchPickAndPlace") {
    config.kind = FetchTaskKind::kPickAndPlace;
    config.block_gripper = false;
    config.gripper_extra_height_m = 0.2;
    config.target_in_the_air = true;
  } else if (base == "FetchSlide") {
    config.kind = FetchTaskKind::kSlide;
    config.block_gripper = true;
    config.gripper_extra_height_m = -0.02;
    config.target_offset = {0.4, 0.0, 0.0};
    config.object_range_m = 0.1;
    config.target_range_m = 0.3;
    config.p_WBase = {0.2869 + 0.05, 0.7441, 0.0};
  } else {
    std::string known;
    for (const std::string& name : ids()) known += (known.empty() ? "" : ", ") + name;
    throw std::invalid_argument("unknown environment '" + id + "' (known: " + known + ")");
  }
  return config;
}

std::vector<std::string> FetchTaskConfig::ids() {
  std::vector<std::string> all;
  for (const char* task : {"FetchReach", "FetchPush", "FetchPickAndPlace", "FetchSlide"}) {
    all.emplace_back(task);
    all.emplace_back(std::string(task) + "Dense");
  }
  return all;
}

}  // namespace nsr::sim
