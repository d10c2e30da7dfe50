// The NSR reset rule (see reset_with_rejection.h).

#include "rl/reset_with_rejection.h"

#include <stdexcept>
#include <string>

namespace nsr::rl {

const GoalObservation& reset_with_rejection(GoalEnv& env, std::optional<std::uint64_t> seed,
                                            std::optional<double> distance) {
  const GoalObservation* observation = &env.reset(seed);
  if (!distance) return *observation;
  int resets = 1;
  while ((observation->achieved_goal - observation->desired_goal).norm() <= *distance) {
    if (resets == kMaxResetsPerEpisode)
      throw std::runtime_error("reset rejection: " + std::to_string(resets) +
                               " resets in a row started with the goal within " +
                               std::to_string(*distance) +
                               " m of the achieved goal (reset_rejection); no goal of this task "
                               "lies farther away");
    observation = &env.reset();
    ++resets;
  }
  return *observation;
}

}  // namespace nsr::rl
