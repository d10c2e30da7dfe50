#pragma once
// The training loop of DDPG+HER / NSR (as the NSR reference's main.py runs it, MPI workers
// included): epochs x cycles; per cycle every worker collects its episodes with exploration and
// stores them, the normalisers take HER samples of the new episodes (averaged over workers), the
// updates run (each on all workers' batches at once), and the targets are soft-updated; evaluation
// runs the deterministic actor. One Trainer is one process of a run: its workers are in-process,
// and a Reducer joins it with the other processes (MPI) so that all of them apply the same summed
// gradients.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "rl/ddpg_learner.h"
#include "rl/goal_env.h"
#include "rl/non_finite_error.h"
#include "rl/normalizer.h"
#include "rl/reducer.h"
#include "rl/thread_pool.h"
#include "rl/trainer_settings.h"
#include "rl/training_worker.h"
#include "rl/update_batch.h"

namespace nsr::rl {

// Makes the environment of worker `global_index` (across processes).
using EnvFactory = std::function<std::unique_ptr<GoalEnv>(int global_index)>;

// What one cycle did, for logs. Counts are totals of the run so far over all processes.
struct CycleReport {
  int epoch = 0;               // of the cycle, from 0
  int cycle = 0;               // within the epoch, from 0
  bool end_of_epoch = false;   // the epoch's last cycle
  std::int64_t env_steps = 0;  // training env steps (evaluation not counted)
  std::int64_t episodes = 0;   // training episodes
  std::int64_t updates = 0;    // minibatch updates (passes of "counts" included)
  bool evaluated = false;      // an evaluation ran after this cycle
  double success_rate = 0.0;   // its result (when evaluated)
  double actor_loss = 0.0;     // means over the cycle's updates
  double critic_loss = 0.0;
  double rnd_loss = 0.0;       // mean over updates and workers
  double weight_mean = 0.0;    // mean sample weight over updates and workers
  double weight_max = 0.0;     // largest sample weight of the cycle
  double time_total_s = 0.0;   // wall time of the run so far
  double time_env_s = 0.0;     // of it, stepping environments (training and evaluation)
  double time_update_s = 0.0;  // of it, sampling and updating
};

// What one minibatch update did.
struct UpdateReport {
  UpdateLosses losses;       // of the learner (the last pass of "counts")
  double rnd_loss = 0.0;     // mean over the workers
  double weight_mean = 0.0;  // mean sample weight over the workers
  double weight_max = 0.0;   // largest sample weight
};

// One process's share of a run.
class Trainer {
 public:
  // Builds the workers (global indices rank * workers + k), their environments from `factory`,
  // the shared learner and normalisers. `reducer` (not owned) joins the processes; null runs
  // alone. Throws std::invalid_argument on bad settings or unsuitable environments.
  Trainer(const TrainerSettings& settings, const EnvFactory& factory, Reducer* reducer = nullptr);
  ~Trainer();

  // ------------------------------------------------------------------ running
  // One cycle, then an evaluation when the schedule asks for one.
  CycleReport run_cycle();
  // Cycles until the run's end, or until `on_cycle` returns false.
  void train(const std::function<bool(const CycleReport&)>& on_cycle = {});
  // Deterministic episodes (evaluation_episodes_per_worker per worker) on the training envs;
  // the fraction, over all workers and processes, that succeed at their last step.
  double evaluate();
  // One minibatch update of every worker (the passes of "counts" included) and their RND steps,
  // on the stored episodes; run_cycle runs updates_per_cycle of them.
  UpdateReport run_update();
  // Whether all epochs x cycles have run.
  bool finished() const;
  // Cycles run so far (of the run; the next cycle's index).
  std::int64_t cycles_done() const { return cycles_done_; }

  // ------------------------------------------------------------------ state
  const TrainerSettings& settings() const { return settings_; }
  DdpgLearner& learner() { return *learner_; }
  const DdpgLearner& learner() const { return *learner_; }
  const Normalizer& observation_normalizer() const { return observation_normalizer_; }
  const Normalizer& goal_normalizer() const { return goal_normalizer_; }
  int worker_count() const { return int(workers_.size()); }
  TrainingWorker& worker(int k) { return *workers_[k]; }
  // Workers of the run over all processes.
  int total_workers() const { return int(workers_.size()) * reducer_->size(); }
  // Processes of the run, and this one's index among them (checkpoint fingerprints).
  int process_count() const { return reducer_->size(); }
  int rank() const { return reducer_->rank(); }
  // The environments' sizes (equal for all workers).
  const GoalEnvSpec& env_spec() const { return workers_.front()->env().spec(); }
  // The deterministic action for one observation (a policy to roll out or render).
  void act(const GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action);

  // Binary state for checkpoints: learner, normalisers, counters, and per worker the random
  // stream, RND and (if `with_buffers`) the replay buffer. `load` throws std::runtime_error
  // when the record does not fit these settings.
  void save(std::ostream& out, bool with_buffers) const;
  void load(std::istream& in);

 private:
  // Rollouts of every worker in lockstep (threads split the workers); returns the number of
  // episodes that succeeded at their last step.
  int run_episodes(bool explore, int episodes_per_worker, std::uint64_t stream);
  // Normalises each worker's current observation and goal into column k of `act_states_`.
  void normalize_current_observations();
  // The normalisers' update from the episodes just collected (as the reference's agent.py).
  void update_normalizers();

  // ------------------------------------------------------------------ the non-finite guard
  // Each throws NonFiniteError naming where the run is (where) and what is not finite:
  // a column of `values` (worker k's observation, goal or action at `step`), a loss of update
  // `u`, or the learner's parameters (checked once per cycle). The run stops before the
  // cycle's report, so nothing of it is logged or checkpointed.
  // "epoch 3, cycle 7", or "epoch 3, cycle 7 (evaluation)" for the evaluation after cycle 7.
  std::string where(bool evaluation) const;
  void check_finite_columns(const Matrix& values, const char* what, int step,
                            bool evaluation) const;
  void check_finite_losses(const UpdateReport& update, int u) const;
  void check_finite_parameters() const;

  TrainerSettings settings_;
  LocalReducer local_reducer_;           // when running alone
  Reducer* reducer_;                     // joins the processes
  std::unique_ptr<ThreadPool> threads_;  // null with one thread
  std::vector<std::unique_ptr<TrainingWorker>> workers_;
  Normalizer observation_normalizer_, goal_normalizer_;  // shared by all workers
  std::unique_ptr<DdpgLearner> learner_;
  UpdateBatch batch_;                // all workers' update batch
  Matrix act_states_, act_actions_;  // one column per worker
  Matrix act_raw_observations_, act_raw_goals_;
  std::vector<Eigen::VectorXd> worker_actions_;           // double actions for the envs
  std::vector<float> rnd_losses_;                         // of the last update, per worker
  std::vector<int> episode_successes_;                    // of the last run_episodes, per worker
  Normalizer::LocalStatistics normalizer_statistics_[2];  // reduction buffers (obs, goal)
  std::int64_t cycles_done_ = 0;
  std::int64_t env_steps_ = 0, episodes_ = 0, updates_ = 0;  // this process's
  double time_total_s_ = 0.0, time_env_s_ = 0.0, time_update_s_ = 0.0;
};

}  // namespace nsr::rl
