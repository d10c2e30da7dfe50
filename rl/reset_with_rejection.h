#pragma once
// The NSR rule that an episode must not start (almost) solved: the env is reset again while
// its achieved goal lies within the rejection distance of the desired one. Training workers,
// evaluation (`nsr eval`) and evaluation videos all start their episodes so.

#include <cstdint>
#include <optional>

#include "rl/goal_env.h"

namespace nsr::rl {

// The most resets reset_with_rejection makes for one episode. A task's goal lands within the
// usual 0.02 m of its object rarely (about 1 % of the Push resets), so this bound is reached
// only by a distance no goal can clear.
inline constexpr int kMaxResetsPerEpisode = 1000;

// env.reset(seed), then env.reset() again while ||achieved_goal - desired_goal|| <= `distance`
// (no rejection without one). Returns the first observation of the episode. Throws
// std::runtime_error, naming the distance, when kMaxResetsPerEpisode resets in a row were all
// rejected.
const GoalObservation& reset_with_rejection(GoalEnv& env, std::optional<std::uint64_t> seed,
                                            std::optional<double> distance);

}  // namespace nsr::rl
