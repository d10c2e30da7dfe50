#include "rl/her_sampler.h"

#include <stdexcept>
#include <string>

#include "rl/normalizer.h"

namespace nsr::rl {

// ---------------------------------------------------------------------------------------------
// Transitions
// ---------------------------------------------------------------------------------------------

Transitions::Transitions(int observation_size, int goal_size, int action_size, int batch_size) {
  if (observation_size < 1 || goal_size < 1 || action_size < 1 || batch_size < 1)
    throw std::invalid_argument("Transitions: sizes and batch size must be positive");
  observations = Matrix::Zero(observation_size, batch_size);
  next_observations = Matrix::Zero(observation_size, batch_size);
  goals = Matrix::Zero(goal_size, batch_size);
  achieved_next = Matrix::Zero(goal_size, batch_size);
  actions = Matrix::Zero(action_size, batch_size);
  rewards = Vector::Zero(batch_size);
  episodes.assign(std::size_t(batch_size), 0);
  steps.assign(std::size_t(batch_size), 0);
  future_steps.assign(std::size_t(batch_size), 0);
  relabelled.assign(std::size_t(batch_size), 0);
}

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

HerSampler::HerSampler(const GoalEnv& reward_env, int max_batch_size, int replay_k)
    : reward_env_(reward_env), max_batch_size_(max_batch_size) {
  if (max_batch_size < 1)
    throw std::invalid_argument("HerSampler: max_batch_size must be positive, got " +
                                std::to_string(max_batch_size));
  if (replay_k < 0)
    throw std::invalid_argument("HerSampler: replay_k must not be negative, got " +
                                std::to_string(replay_k));
  future_p_ = 1.0 - 1.0 / (1.0 + double(replay_k));
  const int goal_size = reward_env.spec().goal_size;
  if (goal_size < 1) throw std::invalid_argument("HerSampler: the environment has no goal size");
  achieved_scratch_ = Eigen::MatrixXd::Zero(goal_size, max_batch_size);
  desired_scratch_ = Eigen::MatrixXd::Zero(goal_size, max_batch_size);
  reward_scratch_ = Eigen::VectorXd::Zero(max_batch_size);
  episode_scratch_.assign(std::size_t(max_batch_size), 0);
  step_scratch_.assign(std::size_t(max_batch_size), 0);
  future_scratch_.assign(std::size_t(max_batch_size), 0);
  relabel_scratch_.assign(std::size_t(max_batch_size), 0);
}

// ---------------------------------------------------------------------------------------------
// Draws
// ---------------------------------------------------------------------------------------------

void HerSampler::draw(int n, int episode_range, int steps_per_episode, Random& rng) {
  const int T = steps_per_episode;
  for (int i = 0; i < n; ++i) episode_scratch_[i] = rng.uniform_int(episode_range);
  for (int i = 0; i < n; ++i) step_scratch_[i] = rng.uniform_int(T);
  for (int i = 0; i < n; ++i) relabel_scratch_[i] = rng.uniform() < future_p_ ? 1 : 0;
  for (int i = 0; i < n; ++i) {
    const int t = step_scratch_[i];
    // U < 1, so offset <= T - t - 1 and future_t <= T (the last achieved goal).
    const int offset = int(rng.uniform() * double(T - t));
    future_scratch_[i] = t + 1 + offset;
  }
}

void HerSampler::check_buffer(const EpisodeBuffer& buffer, const char* caller) const {
  if (buffer.goal_size() != reward_env_.spec().goal_size)
    throw std::invalid_argument(
        std::string(caller) + ": the buffer's goal size " + std::to_string(buffer.goal_size()) +
        " differs from the environment's " + std::to_string(reward_env_.spec().goal_size));
  if (buffer.size_episodes() < 1)
    throw std::invalid_argument(std::string(caller) + ": the buffer holds no episode");
}

// ---------------------------------------------------------------------------------------------
// Minibatches
// ---------------------------------------------------------------------------------------------

void HerSampler::sample(const EpisodeBuffer& buffer, Random& rng, Transitions& out) {
  check_buffer(buffer, "HerSampler::sample");
  const int B = out.batch_size();
  if (B < 1 || B > max_batch_size_)
    throw std::invalid_argument("HerSampler::sample: batch of " + std::to_string(B) +
                                " samples is outside 1.." + std::to_string(max_batch_size_));
  const auto expect = [&](const char* what, const Matrix& m, int rows) {
    if (m.rows() != rows || m.cols() != B)
      throw std::invalid_argument(std::string("HerSampler::sample: Transitions ") + what + " is " +
                                  std::to_string(m.rows()) + " x " + std::to_string(m.cols()) +
                                  ", expected " + std::to_string(rows) + " x " + std::to_string(B));
  };
  expect("observations", out.observations, buffer.observation_size());
  expect("next_observations", out.next_observations, buffer.observation_size());
  expect("goals", out.goals, buffer.goal_size());
  expect("achieved_next", out.achieved_next, buffer.goal_size());
  expect("actions", out.actions, buffer.action_size());
  if (out.episodes.size() != std::size_t(B) || out.steps.size() != std::size_t(B) ||
      out.future_steps.size() != std::size_t(B) || out.relabelled.size() != std::size_t(B))
    throw std::invalid_argument("HerSampler::sample: Transitions index arrays are not of size B");

  // Stored episodes are slots 0 .. size - 1, so the drawn index is the slot.
  draw(B, buffer.size_episodes(), buffer.steps_per_episode(), rng);

  for (int i = 0; i < B; ++i) {
    const int e = episode_scratch_[i];
    const int t = step_scratch_[i];
    const bool relabel = relabel_scratch_[i] != 0;
    out.episodes[i] = e;
    out.steps[i] = t;
    out.future_steps[i] = future_scratch_[i];
    out.relabelled[i] = relabel_scratch_[i];
    out.observations.col(i) = buffer.observation(e, t);
    out.next_observations.col(i) = buffer.observation(e, t + 1);
    out.actions.col(i) = buffer.action(e, t);
    out.achieved_next.col(i) = buffer.achieved_goal(e, t + 1);
    out.goals.col(i) =
        relabel ? buffer.achieved_goal(e, future_scratch_[i]) : buffer.desired_goal(e);
    achieved_scratch_.col(i) = out.achieved_next.col(i).cast<double>();
    desired_scratch_.col(i) = out.goals.col(i).cast<double>();
  }

  // Rewards of every sample, from the unclipped goals.
  reward_env_.compute_reward(achieved_scratch_.leftCols(B), desired_scratch_.leftCols(B),
                             reward_scratch_.head(B));
  out.rewards = reward_scratch_.head(B).cast<float>();

  Normalizer::clip_raw(out.observations);
  Normalizer::clip_raw(out.next_observations);
  Normalizer::clip_raw(out.goals);
}

// ---------------------------------------------------------------------------------------------
// Normaliser samples
// ---------------------------------------------------------------------------------------------

void HerSampler::sample_for_normalizer(const EpisodeBuffer& buffer, int recent_episodes,
                                       Random& rng, MatrixRef observations, MatrixRef goals) {
  check_buffer(buffer, "HerSampler::sample_for_normalizer");
  const auto n = int(observations.cols());
  if (n < 1 || n > max_batch_size_)
    throw std::invalid_argument("HerSampler::sample_for_normalizer: " + std::to_string(n) +
                                " samples is outside 1.." + std::to_string(max_batch_size_));
  if (observations.rows() != buffer.observation_size() || goals.rows() != buffer.goal_size() ||
      goals.cols() != n)
    throw std::invalid_argument("HerSampler::sample_for_normalizer: expected observations " +
                                std::to_string(buffer.observation_size()) + " x n and goals " +
                                std::to_string(buffer.goal_size()) + " x n, got " +
                                std::to_string(observations.rows()) + " x " + std::to_string(n) +
                                " and " + std::to_string(goals.rows()) + " x " +
                                std::to_string(goals.cols()));
  if (recent_episodes < 1 || recent_episodes > buffer.size_episodes())
    throw std::invalid_argument("HerSampler::sample_for_normalizer: recent_episodes " +
                                std::to_string(recent_episodes) + " is outside 1.." +
                                std::to_string(buffer.size_episodes()));

  draw(n, recent_episodes, buffer.steps_per_episode(), rng);
  for (int i = 0; i < n; ++i) {
    const int e = buffer.recent_slot(episode_scratch_[i]);
    const int t = step_scratch_[i];
    observations.col(i) = buffer.observation(e, t);
    goals.col(i) = relabel_scratch_[i] != 0 ? buffer.achieved_goal(e, future_scratch_[i])
                                            : buffer.desired_goal(e);
  }
  Normalizer::clip_raw(observations);
  Normalizer::clip_raw(goals);
}

}  // namespace nsr::rl
