#include "rl/training_worker.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "rl/reset_with_rejection.h"

namespace nsr::rl {

TrainingWorker::TrainingWorker(std::unique_ptr<GoalEnv> env, int local_index, int global_index,
                               const TrainerSettings& settings)
    : global_index_(global_index),
      column_offset_(local_index * settings.batch_size),
      env_(std::move(env)),
      random_(settings.seed + std::uint64_t(global_index)),
      buffer_(env_->spec().observation_size, env_->spec().goal_size, env_->spec().action_size,
              env_->spec().max_episode_steps, settings.buffer_transitions, settings.overwrite),
      // Batches of B, and the normalisers' T x rollouts samples per cycle.
      sampler_(*env_,
               std::max(settings.batch_size,
                        env_->spec().max_episode_steps * settings.rollouts_per_worker),
               settings.replay_k),
      transitions_(env_->spec().observation_size, env_->spec().goal_size, env_->spec().action_size,
                   settings.batch_size),
      rnd_(env_->spec().observation_size, settings.batch_size, random_, settings.rnd),
      weighting_(settings.weighting, settings.weighting_parameters, settings.batch_size),
      episode_(env_->spec().observation_size, env_->spec().goal_size, env_->spec().action_size,
               env_->spec().max_episode_steps),
      novelty_(Vector::Zero(settings.batch_size)),
      normalizer_observations_(Matrix::Zero(
          env_->spec().observation_size,
          Eigen::Index(env_->spec().max_episode_steps) * settings.rollouts_per_worker)),
      normalizer_goals_(Matrix::Zero(env_->spec().goal_size, normalizer_observations_.cols())) {}

// ---------------------------------------------------------------------------------------------
// Episodes
// ---------------------------------------------------------------------------------------------

void TrainingWorker::begin_episode(const TrainerSettings& settings,
                                   std::optional<std::uint64_t> seed) {
  observation_ = &reset_with_rejection(*env_, seed, settings.reset_rejection_threshold);
  episode_.observations.col(0) = observation_->observation.cast<float>();
  episode_.achieved_goals.col(0) = observation_->achieved_goal.cast<float>();
  episode_.desired_goal = observation_->desired_goal.cast<float>();
}

const StepResult& TrainingWorker::step_episode(int t,
                                               const Eigen::Ref<const Eigen::VectorXd>& action) {
  const StepResult& result = env_->step(action);
  observation_ = &result.observation;
  episode_.actions.col(t) = action.cast<float>();
  episode_.observations.col(t + 1) = observation_->observation.cast<float>();
  episode_.achieved_goals.col(t + 1) = observation_->achieved_goal.cast<float>();
  return result;
}

void TrainingWorker::explore(Eigen::Ref<Eigen::VectorXd> action, const TrainerSettings& settings) {
  // Gaussian noise, clipped; then with probability random_eps a uniform action instead.
  for (Eigen::Index i = 0; i < action.size(); ++i)
    action[i] = std::clamp(action[i] + settings.noise_eps * random_.normal(), -1.0, 1.0);
  if (random_.uniform() < settings.random_eps)
    for (Eigen::Index i = 0; i < action.size(); ++i) action[i] = random_.uniform(-1.0, 1.0);
}

void TrainingWorker::store_episode() { buffer_.store(episode_, &random_); }

// ---------------------------------------------------------------------------------------------
// Updates
// ---------------------------------------------------------------------------------------------

void TrainingWorker::accumulate_normalizer_samples(int recent_episodes,
                                                   Normalizer& observation_normalizer,
                                                   Normalizer& goal_normalizer) {
  const Eigen::Index n = Eigen::Index(env_->spec().max_episode_steps) * recent_episodes;
  if (n > normalizer_observations_.cols())
    throw std::invalid_argument("TrainingWorker: more recent episodes than rollouts per cycle");
  sampler_.sample_for_normalizer(buffer_, recent_episodes, random_,
                                 normalizer_observations_.leftCols(n),
                                 normalizer_goals_.leftCols(n));
  observation_normalizer.accumulate(normalizer_observations_.leftCols(n));
  goal_normalizer.accumulate(normalizer_goals_.leftCols(n));
}

void TrainingWorker::prepare_batch(const Normalizer& observation_normalizer,
                                   const Normalizer& goal_normalizer, UpdateBatch& batch) {
  const int observation_size = env_->spec().observation_size;
  const int goal_size = env_->spec().goal_size;
  const Eigen::Index b = batch.batch_per_worker, offset = column_offset_;
  sampler_.sample(buffer_, random_, transitions_);
  // x = [o_norm; g_norm], x' = [o'_norm; g_norm] (the same, possibly relabelled, goal).
  observation_normalizer.normalize(transitions_.observations,
                                   batch.states.topRows(observation_size).middleCols(offset, b));
  goal_normalizer.normalize(transitions_.goals,
                            batch.states.bottomRows(goal_size).middleCols(offset, b));
  observation_normalizer.normalize(
      transitions_.next_observations,
      batch.next_states.topRows(observation_size).middleCols(offset, b));
  batch.next_states.bottomRows(goal_size).middleCols(offset, b) =
      batch.states.bottomRows(goal_size).middleCols(offset, b);
  batch.actions.middleCols(offset, b) = transitions_.actions;
  batch.rewards.segment(offset, b) = transitions_.rewards;
  // The novelty of the normalised next observation, before this update's RND step.
  rnd_.compute_novelty(batch.next_states.topRows(observation_size).middleCols(offset, b), novelty_);
  weighting_.compute(novelty_, random_);
  write_pass_weights(0, batch);
}

void TrainingWorker::write_pass_weights(int pass, UpdateBatch& batch) const {
  const Eigen::Index b = batch.batch_per_worker, offset = column_offset_;
  batch.critic_weights.segment(offset, b) = weighting_.critic_weights(pass);
  batch.actor_weights.segment(offset, b) = weighting_.actor_weights(pass);
  batch.action_penalty_weights.segment(offset, b) = weighting_.action_penalty_weights(pass);
}

}  // namespace nsr::rl
