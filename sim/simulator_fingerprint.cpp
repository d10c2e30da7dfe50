#include "sim/simulator_fingerprint.h"

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "sim/fetch_env.h"
#include "sim/fetch_task.h"

namespace nsr::sim {
namespace {

// FNV-1a over the bytes of doubles.
struct Fnv1a {
  std::uint64_t state = 14695981039346656037ull;
  void add(const Eigen::VectorXd& values) {
    for (Eigen::Index i = 0; i < values.size(); ++i) {
      unsigned char bytes[sizeof(double)];
      const double value = values[i];
      std::memcpy(bytes, &value, sizeof bytes);
      for (unsigned char byte : bytes) state = (state ^ byte) * 1099511628211ull;
    }
  }
};

// The probe's actions: down onto the table and along it, the fingers closing, then back up.
constexpr std::array<std::array<double, 4>, 8> kProbeActions = {{{0.3, -0.2, -1.0, -1.0},
                                                                 {0.5, 0.1, -1.0, -1.0},
                                                                 {-0.4, 0.6, -0.8, 1.0},
                                                                 {-0.9, 0.2, -0.5, 1.0},
                                                                 {0.2, -0.7, 0.3, -1.0},
                                                                 {1.0, 1.0, -1.0, -0.5},
                                                                 {-1.0, -0.3, 0.6, 0.2},
                                                                 {0.1, 0.4, 1.0, -1.0}}};

}  // namespace

std::string simulator_fingerprint(bool exact_mujoco_joints) {
  Fnv1a hash;
  for (const char* id : {"FetchReach", "FetchPush", "FetchPickAndPlace", "FetchSlide"}) {
    FetchTaskConfig config = FetchTaskConfig::from_id(id);
    config.exact_mujoco_joints = exact_mujoco_joints;
    FetchEnv env(config);
    // The object next to the gripper's start, so that the probe strikes it.
    ResetOverrides overrides;
    if (config.has_object) overrides.object_xy = env.initial_gripper_position().head<2>();
    rl::GoalObservation observation = env.reset(std::uint64_t{0}, overrides);
    hash.add(observation.observation);
    for (const auto& a : kProbeActions) {
      observation = env.step(Eigen::Vector4d(a[0], a[1], a[2], a[3])).observation;
      hash.add(observation.observation);
      hash.add(observation.achieved_goal);
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash.state));
  return text;
}

const std::string& default_simulator_fingerprint() {
  static const std::string fingerprint =
      simulator_fingerprint(FetchTaskConfig{}.exact_mujoco_joints);
  return fingerprint;
}

}  // namespace nsr::sim
