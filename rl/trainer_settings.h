#pragma once
// Everything that defines a DDPG+HER / NSR training run besides the environment (the NSR
// reference's main.py and agent.py, MPI workers included): the loop sizes, replay and HER,
// exploration, evaluation, the sample weighting and the networks' hyperparameters. Defaults are the
// NSR reference's.

#include <cstdint>
#include <optional>
#include <string_view>

#include "rl/ddpg_learner.h"
#include "rl/episode_buffer.h"
#include "rl/random_network_distillation.h"
#include "rl/sample_weighting.h"

namespace nsr::rl {

// The settings of one run (per process; `workers` are this process's in-process workers).
struct TrainerSettings {
  // ------------------------------------------------------------------ the loop
  int workers = 1;              // K in-process workers, each with its own env, buffer and RND
  int rollouts_per_worker = 1;  // episodes per worker per cycle (NSR 1, TianhongDai 2)
  int epochs = 50;              // epochs of the run
  int cycles_per_epoch = 50;    // cycles per epoch
  int updates_per_cycle = 40;   // minibatch updates per cycle (x2, x3, x5 ablations: 80, ...)
  int batch_size = 256;         // per worker
  // ------------------------------------------------------------------ replay and HER
  std::int64_t buffer_transitions = 700000;  // per worker (NSR: 7e5 // 50 episodes)
  OverwritePolicy overwrite = OverwritePolicy::kFifo;
  int replay_k = 4;  // future_p = 1 - 1/(1 + k) = 0.8
  // ------------------------------------------------------------------ exploration
  double noise_eps = 0.2;   // Gaussian action noise
  double random_eps = 0.3;  // probability of a uniformly random action
  // ------------------------------------------------------------------ evaluation
  int evaluation_episodes_per_worker = 10;
  // Evaluate after every cycle during the first this many epochs (the NSR reference's
  // FetchReach protocol; 0 for the object tasks), and after every epoch always.
  int evaluate_every_cycle_epochs = 0;
  // Reset again while ||ag - g|| <= this after a reset (NSR: 0.02); none if unset.
  std::optional<double> reset_rejection_threshold = 0.02;
  // ------------------------------------------------------------------ NSR
  WeightingMode weighting = WeightingMode::kNsr;
  WeightingParameters weighting_parameters;
  RndSettings rnd;
  // ------------------------------------------------------------------ networks
  DdpgSettings ddpg;
  // ------------------------------------------------------------------ randomness and threads
  std::uint64_t seed = 0;  // worker g of the run (all processes) uses seed + g
  int threads = 1;         // threads of this process (updates, rollouts)
};

// The NSR reference's protocol for a task id (its main.py's loop and evaluation): the defaults
// above, with FetchReach (and its Dense variant) also evaluated after every cycle of the first
// epoch.
inline TrainerSettings nsr_reference_settings(std::string_view env_id) {
  TrainerSettings settings;
  if (env_id.starts_with("FetchReach")) settings.evaluate_every_cycle_epochs = 1;
  return settings;
}

}  // namespace nsr::rl
