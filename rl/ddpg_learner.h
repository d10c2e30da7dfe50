#pragma once
// DDPG's networks and update, as the HER references run it: actor [o||g] -> 256 -> 256 -> 256
// -> tanh(act), critic [o||g||a] -> 256 -> 256 -> 256 -> 1, target copies soft-updated once per
// cycle, Adam (lr 1e-3) on both. One update takes the K workers' batches together (one set of
// matrix products), optionally split over threads by columns, and applies the sum over workers
// (and over MPI processes) of each worker's mean gradient, as the reference's allreduce does:
//   target  y = clamp(r + gamma Q'(x', pi'(x')), -1/(1 - gamma), 0)        (no gradient)
//   actor   L_pi = -mean_i(wa_i Q(x_i, pi(x_i))) + action_l2 mean_ij(p_i pi_ij(x)^2)
//           (wa: actor weights; p: action-penalty weights, ones but in the "counts" passes)
//   critic  L_Q  =  mean_i((wc_i (y_i - Q(x_i, a_i)))^2)                    (wc: critic weights)
// The actor step comes first, then the critic step; since the actor step does not touch the
// critic, both losses are evaluated from the pre-update parameters in one pass, and the critic
// runs once over [x, a] and [x, pi(x)] side by side. The weights carry no gradient.

#include <iosfwd>
#include <memory>
#include <vector>

#include "rl/adam.h"
#include "rl/mlp.h"
#include "rl/mlp_workspace.h"
#include "rl/random.h"
#include "rl/reducer.h"
#include "rl/tensor.h"
#include "rl/thread_pool.h"
#include "rl/update_batch.h"

namespace nsr::rl {

// The learner's hyperparameters (the NSR reference code's: main.py's arguments, agent.py).
struct DdpgSettings {
  int hidden_size = 256;               // width of the hidden layers
  int hidden_layers = 3;               // hidden layers of actor and critic
  float actor_learning_rate = 1e-3f;   // Adam
  float critic_learning_rate = 1e-3f;  // Adam
  float gamma = 0.98f;                 // discount; the target is clipped to [-1/(1-gamma), 0]
  float tau = 0.05f;                   // target <- tau online + (1 - tau) target
  float action_l2 = 1.0f;              // coefficient of mean(pi^2) in the actor loss
};

// The losses of one update (means over the workers of each worker's loss).
struct UpdateLosses {
  double actor = 0.0;   // L_pi, its L2 term included
  double critic = 0.0;  // L_Q
};

// Actor, critic, their targets and optimisers.
class DdpgLearner {
 public:
  // Networks for the given sizes, initialised from `random` (actor, then critic; the targets
  // are hard copies). Updates take batches of up to `max_update_columns` columns and `act`
  // up to `max_act_columns`. `threads` (not owned, may be null) splits each update's columns.
  DdpgLearner(int observation_size, int goal_size, int action_size, Eigen::Index max_update_columns,
              Eigen::Index max_act_columns, Random& random, DdpgSettings settings = {},
              ThreadPool* threads = nullptr);

  // ------------------------------------------------------------------ acting
  // The actor's deterministic actions pi(x) for the columns of `states` ([o_norm; g_norm]).
  void act(ConstMatrixRef states, MatrixRef actions);

  // ------------------------------------------------------------------ learning
  // One update from `batch`: gradients summed over its workers and, through `reducer`, over
  // processes; an actor Adam step, then a critic Adam step.
  UpdateLosses update(const UpdateBatch& batch, Reducer& reducer);
  // The soft target update (once per cycle).
  void update_targets();

  // ------------------------------------------------------------------ state
  const DdpgSettings& settings() const { return settings_; }
  Mlp& actor() { return actor_; }
  Mlp& critic() { return critic_; }
  const Mlp& actor() const { return actor_; }
  const Mlp& critic() const { return critic_; }
  const Mlp& target_actor() const { return target_actor_; }
  const Mlp& target_critic() const { return target_critic_; }
  const Adam& actor_optimizer() const { return actor_adam_; }
  const Adam& critic_optimizer() const { return critic_adam_; }
  // The gradients of the last update (after the reduction), for tests.
  const Vector& actor_gradients() const { return actor_gradients_; }
  const Vector& critic_gradients() const { return critic_gradients_; }
  // Binary state (four networks, two optimisers) for checkpoints; `load` throws
  // std::runtime_error on a shape mismatch or a short stream.
  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  // The buffers of one thread's share of an update.
  struct Workspaces {
    Workspaces(const DdpgLearner& learner, Eigen::Index columns);
    MlpWorkspace actor, critic, target_actor, target_critic;
    double actor_loss = 0.0, critic_loss = 0.0;  // this share's sums
  };
  // Gradients and loss sums of columns [begin, end) of `batch` into `workspaces`.
  void accumulate(const UpdateBatch& batch, Eigen::Index begin, Eigen::Index end,
                  Workspaces& workspaces) const;

  DdpgSettings settings_;
  int observation_size_, goal_size_, action_size_;
  Mlp actor_, critic_, target_actor_, target_critic_;
  Adam actor_adam_, critic_adam_;
  ThreadPool* threads_;                                  // not owned; null: the caller's only
  std::vector<std::unique_ptr<Workspaces>> workspaces_;  // one per thread
  MlpWorkspace act_workspace_;                           // for `act`
  Vector actor_gradients_, critic_gradients_;            // summed over threads and processes
};

}  // namespace nsr::rl
