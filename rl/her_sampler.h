#pragma once
// Hindsight Experience Replay with the "future" strategy (the NSR reference's memory.py, the
// algorithm of TianhongDai's her.py and openai/baselines' her_sampler.py): minibatches of
// transitions drawn uniformly from an EpisodeBuffer, a fraction future_p = 1 - 1/(1 + k) of them
// relabelled with an achieved goal from later in the same episode, and every reward recomputed
// by the environment's compute_reward. Also the samples the normalisers are updated from
// (as the reference's memory.py draws them for its normalisers). Sampling allocates nothing.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "rl/episode_buffer.h"
#include "rl/goal_env.h"
#include "rl/random.h"
#include "rl/tensor.h"

namespace nsr::rl {

// ---------------------------------------------------------------------------------------------
// A sampled minibatch
// ---------------------------------------------------------------------------------------------

// B transitions, one column (or entry) per sample. Sized at construction; sample() fills all B.
struct Transitions {
  Matrix observations;       // observation_size x B: s_t, clipped to ±200
  Matrix next_observations;  // observation_size x B: s_{t+1}, clipped to ±200
  Matrix goals;              // goal_size x B: g, or ag_{future_t} when relabelled; clipped
  Matrix achieved_next;      // goal_size x B: ag_{t+1} (what the reward was computed from)
  Matrix actions;            // action_size x B: a_t (not clipped)
  Vector rewards;            // B: compute_reward(ag_{t+1}, goal)
  // Where each sample came from (for tests and diagnostics).
  std::vector<int> episodes;             // buffer slot
  std::vector<int> steps;                // t in [0, T)
  std::vector<int> future_steps;         // t + 1 + offset in [t + 1, T] (drawn for every sample)
  std::vector<std::uint8_t> relabelled;  // 1 when goal = ag_{future_t}

  // An empty batch (no storage).
  Transitions() = default;
  // Storage for batch_size samples of the given sizes. Throws std::invalid_argument for
  // non-positive sizes.
  Transitions(int observation_size, int goal_size, int action_size, int batch_size);
  // B.
  int batch_size() const { return int(rewards.size()); }
};

// ---------------------------------------------------------------------------------------------
// The sampler
// ---------------------------------------------------------------------------------------------

class HerSampler {
 public:
  // A sampler whose rewards come from `reward_env.compute_reward` (the env must outlive the
  // sampler), for batches of up to max_batch_size samples, relabelling with probability
  // 1 - 1/(1 + replay_k). Sizes its reward buffers now. Throws std::invalid_argument for
  // max_batch_size < 1 or replay_k < 0.
  HerSampler(const GoalEnv& reward_env, int max_batch_size, int replay_k = 4);

  // Fills `out` (its batch_size() samples) from `buffer` (as the reference's memory.py): per
  // sample an episode uniform over the stored ones and t uniform in [0, T); per sample a relabel
  // draw U < future_p; per sample a future step t + 1 + floor(U (T - t)); relabelled goals
  // g = ag_{future_t}; all rewards compute_reward(ag_{t+1}, g); then s, s' and g clipped to
  // ±200. The draws are made in that order, each for the whole batch, as the reference's
  // vectorised numpy calls. Throws std::invalid_argument for an empty buffer, sizes that differ
  // between buffer, env and `out`, or a batch above max_batch_size(). Allocates nothing.
  void sample(const EpisodeBuffer& buffer, Random& rng, Transitions& out);

  // The normalisers' samples (the reference's memory.py and agent.py: draw, relabel, take s_t):
  // observations.cols() samples drawn as in sample() but with the episode uniform over the
  // `recent_episodes` most recently stored ones (the episodes just collected), giving s_t and the
  // possibly relabelled goal, both clipped to ±200. `observations` is observation_size x n and
  // `goals` goal_size x n. Throws std::invalid_argument on wrong shapes or recent_episodes outside
  // [1, episodes held]. Allocates nothing.
  void sample_for_normalizer(const EpisodeBuffer& buffer, int recent_episodes, Random& rng,
                             MatrixRef observations, MatrixRef goals);

  // The relabelling probability future_p.
  double future_probability() const { return future_p_; }
  int max_batch_size() const { return max_batch_size_; }

 private:
  // The draws of n samples into the scratch arrays, in the reference's order: n episode
  // indices uniform in [0, episode_range), n steps t, n relabel flags, n future steps.
  void draw(int n, int episode_range, int steps_per_episode, Random& rng);
  // Throws unless buffer and env agree on the goal size and the buffer holds an episode.
  void check_buffer(const EpisodeBuffer& buffer, const char* caller) const;

  const GoalEnv& reward_env_;
  int max_batch_size_;
  double future_p_;
  // Scratch sized for the largest batch at construction, so sampling allocates nothing (and one
  // sampler serves one thread at a time).
  Eigen::MatrixXd achieved_scratch_;  // goal_size x max batch: ag_{t+1} for compute_reward
  Eigen::MatrixXd desired_scratch_;   // goal_size x max batch: the goals for compute_reward
  Eigen::VectorXd reward_scratch_;    // max batch
  std::vector<int> episode_scratch_;  // drawn episode indices (before mapping to slots)
  std::vector<int> step_scratch_;
  std::vector<int> future_scratch_;
  std::vector<std::uint8_t> relabel_scratch_;
};

}  // namespace nsr::rl
