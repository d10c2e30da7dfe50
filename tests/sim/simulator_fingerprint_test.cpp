// The simulator's fingerprint: the same for the same build, different for different physics.

#include "sim/simulator_fingerprint.h"

#include <gtest/gtest.h>

#include <string>

#include "sim/fetch_task.h"

namespace nsr::sim {
namespace {

TEST(SimulatorFingerprint, SameBuildSameFingerprintOtherPhysicsAnother) {
  const std::string exact = simulator_fingerprint(true);
  EXPECT_EQ(exact.size(), 16u);
  EXPECT_EQ(exact.find_first_not_of("0123456789abcdef"), std::string::npos) << exact;
  EXPECT_EQ(simulator_fingerprint(true), exact);   // deterministic
  EXPECT_NE(simulator_fingerprint(false), exact);  // the approximate arm is another simulator
  EXPECT_EQ(default_simulator_fingerprint(),
            simulator_fingerprint(FetchTaskConfig{}.exact_mujoco_joints));
}

}  // namespace
}  // namespace nsr::sim
