#pragma once
// One (virtual) worker of a run, as one MPI rank of the reference owns it: its environment,
// random stream, replay buffer, HER sampler, RND and sample weighting, and the buffers of its
// share of an update. The actor, critic and normalisers are shared (rl/trainer).

#include <cstdint>
#include <memory>

#include "rl/episode_buffer.h"
#include "rl/goal_env.h"
#include "rl/her_sampler.h"
#include "rl/normalizer.h"
#include "rl/random.h"
#include "rl/random_network_distillation.h"
#include "rl/sample_weighting.h"
#include "rl/trainer_settings.h"
#include "rl/update_batch.h"

namespace nsr::rl {

// A worker: what is its own, and what it does alone.
class TrainingWorker {
 public:
  // Worker `local_index` of this process and `global_index` of the run (across processes),
  // seeded settings.seed + global_index; its RND is initialised from its own stream. Throws
  // std::invalid_argument when the env's sizes do not suit the learner (a goal per step).
  TrainingWorker(std::unique_ptr<GoalEnv> env, int local_index, int global_index,
                 const TrainerSettings& settings);

  // ------------------------------------------------------------------ episodes
  // Resets the env (reseeding it when `seed` is given), again while ||ag - g|| <= the rejection
  // threshold; the episode's first observation is stored in `episode()`.
  void begin_episode(const TrainerSettings& settings, std::optional<std::uint64_t> seed);
  // Steps the env with `action`, records the step at index t of `episode()`. Returns the step.
  const StepResult& step_episode(int t, const Eigen::Ref<const Eigen::VectorXd>& action);
  // The exploration noise of the reference's agent.py applied in place to a deterministic action.
  void explore(Eigen::Ref<Eigen::VectorXd> action, const TrainerSettings& settings);
  // Stores the recorded episode in the replay buffer.
  void store_episode();

  // ------------------------------------------------------------------ updates
  // Adds HER samples of the `recent_episodes` newest episodes to the normalisers' local sums.
  void accumulate_normalizer_samples(int recent_episodes, Normalizer& observation_normalizer,
                                     Normalizer& goal_normalizer);
  // Samples this worker's batch, normalises it into its columns of `batch`, computes its RND
  // novelty and the sample weights (pass 0 written into `batch`).
  void prepare_batch(const Normalizer& observation_normalizer, const Normalizer& goal_normalizer,
                     UpdateBatch& batch);
  // Writes the weights of pass `pass` into this worker's columns of `batch`.
  void write_pass_weights(int pass, UpdateBatch& batch) const;
  // The RND step on the last batch; returns its loss.
  float train_rnd() { return rnd_.train(); }

  // ------------------------------------------------------------------ state
  int global_index() const { return global_index_; }
  GoalEnv& env() { return *env_; }
  const GoalObservation& observation() const { return *observation_; }
  const Episode& episode() const { return episode_; }
  EpisodeBuffer& buffer() { return buffer_; }
  const EpisodeBuffer& buffer() const { return buffer_; }
  Random& random() { return random_; }
  const Random& random() const { return random_; }
  RandomNetworkDistillation& rnd() { return rnd_; }
  const RandomNetworkDistillation& rnd() const { return rnd_; }
  const SampleWeighting& weighting() const { return weighting_; }

 private:
  int global_index_;               // among all workers of the run
  int column_offset_;              // first column in an UpdateBatch (local index * B)
  std::unique_ptr<GoalEnv> env_;   // its environment
  Random random_;                  // exploration, HER, random weights
  EpisodeBuffer buffer_;           // its episodes only
  HerSampler sampler_;             // rewards from env_'s compute_reward
  Transitions transitions_;        // the last sampled batch (raw)
  RandomNetworkDistillation rnd_;  // its own, never synchronised
  SampleWeighting weighting_;      // weights from its RND's novelty
  Episode episode_;                // the episode being collected
  const GoalObservation* observation_ = nullptr;  // the env's current observation
  Vector novelty_;                                // of the last batch
  Matrix normalizer_observations_;                // normaliser samples (obs x T * episodes)
  Matrix normalizer_goals_;
};

}  // namespace nsr::rl
