// Steps FetchPush through the installed nsr-bullet library: one episode of a fixed action,
// then prints the block's final position ("block x y z") and whether the episode succeeded.

#include <cstdio>
#include <cstdlib>

#include "sim/fetch_env.h"

int main() {
  // The package's data folder, unless NSR_BULLET_DATA_DIR already names one.
  setenv("NSR_BULLET_DATA_DIR", NSR_BULLET_INSTALLED_DATA_DIR, 0);
  nsr::sim::FetchEnv env(nsr::sim::FetchTaskConfig::from_id("FetchPush"));
  env.reset(7);
  Eigen::VectorXd action(4);
  action << 0.3, -0.2, -0.4, 0.0;
  double success = 0.0;
  for (int step = 0; step < 50; ++step) success = env.step(action).is_success;
  const Eigen::VectorXd& block = env.observation().achieved_goal;
  std::printf("block %.6f %.6f %.6f\nsuccess %.0f\n", block[0], block[1], block[2], success);
  return 0;
}
