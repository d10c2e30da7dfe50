#pragma once
// One update's minibatch as the learner takes it: the K workers' HER samples, normalised and
// side by side. Column j is one transition; worker k owns columns [k B, (k + 1) B).

#include "rl/tensor.h"

namespace nsr::rl {

// The normalised transitions and the constant loss weights of one update.
struct UpdateBatch {
  // Buffers for `workers` workers of `batch_per_worker` samples each.
  UpdateBatch(int observation_size, int goal_size, int action_size, int workers,
              int batch_per_worker)
      : workers(workers),
        batch_per_worker(batch_per_worker),
        states(
            Matrix::Zero(observation_size + goal_size, Eigen::Index(workers) * batch_per_worker)),
        next_states(Matrix::Zero(states.rows(), states.cols())),
        actions(Matrix::Zero(action_size, states.cols())),
        rewards(Vector::Zero(states.cols())),
        critic_weights(Vector::Ones(states.cols())),
        actor_weights(Vector::Ones(states.cols())),
        action_penalty_weights(Vector::Ones(states.cols())) {}

  // Transitions in the batch, all workers together.
  Eigen::Index columns() const { return states.cols(); }

  int workers;                    // K: each worker's batch has its own mean in the losses
  int batch_per_worker;           // B (256)
  Matrix states;                  // [o_norm; g_norm] of s_t, (obs + goal) x K B
  Matrix next_states;             // [o'_norm; g_norm] of s_{t+1}
  Matrix actions;                 // a_t as stored (not clipped, not normalised)
  Vector rewards;                 // r = compute_reward(ag_{t+1}, g)
  Vector critic_weights;          // multiplies the TD error inside the square
  Vector actor_weights;           // multiplies Q in the actor loss
  Vector action_penalty_weights;  // multiplies the sample's pi^2 term (ones but in "counts")
};

}  // namespace nsr::rl
