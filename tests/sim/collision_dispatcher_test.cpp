// The narrowphase's savings (sim/collision_dispatcher): skipping the apart pairs changes no
// contact, so every task steps bit for bit as with Bullet's narrowphase on every pair.

#include "sim/collision_dispatcher.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "sim/fetch_env.h"
#include "sim/physics_world.h"

namespace nsr::sim {
namespace {

// Every observation of two episodes of uniform random actions (the fingers strike the table and
// the object; the second episode after a reset), with or without the skipping of apart pairs.
struct Rollout {
  std::vector<double> observations;
  long skipped = 0;
  long processed = 0;
};
Rollout random_rollout(const std::string& task, bool skip_apart_pairs) {
  FetchTaskConfig config = FetchTaskConfig::from_id(task);
  config.skip_apart_pairs = skip_apart_pairs;
  FetchEnv env(config);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Rollout rollout;
  for (int episode = 0; episode < 2; ++episode) {
    env.reset(std::uint64_t(episode));
    for (int step = 0; step < 50; ++step) {
      const Eigen::Vector4d action(uniform(rng), uniform(rng), uniform(rng), uniform(rng));
      const Eigen::VectorXd& o = env.step(action).observation.observation;
      rollout.observations.insert(rollout.observations.end(), o.data(), o.data() + o.size());
    }
  }
  rollout.skipped = env.world().collision_dispatcher().skipped_pair_count();
  rollout.processed = env.world().collision_dispatcher().processed_pair_count();
  return rollout;
}

TEST(CollisionDispatcher, SkippingApartPairsChangesNothing) {
  for (const char* task : {"FetchReach", "FetchPush", "FetchPickAndPlace", "FetchSlide"}) {
    const Rollout bullet = random_rollout(task, false);
    const Rollout skipping = random_rollout(task, true);
    EXPECT_EQ(bullet.skipped, 0) << task;
    ASSERT_EQ(bullet.observations.size(), skipping.observations.size());
    EXPECT_EQ(std::memcmp(bullet.observations.data(), skipping.observations.data(),
                          bullet.observations.size() * sizeof(double)),
              0)
        << task << ": the observations differ";
    // Most pairs are apart most of the time (measured: 85-98 % of the narrowphase calls).
    EXPECT_GT(skipping.skipped, 4 * skipping.processed) << task;
    EXPECT_EQ(skipping.skipped + skipping.processed, bullet.processed) << task;
  }
}

}  // namespace
}  // namespace nsr::sim
