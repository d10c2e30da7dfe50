#pragma once
// Random network distillation (RND), as the NSR reference runs it: a frozen random target
// network o -> 128 -> ReLU -> 128 and a trained predictor o -> 128 -> ReLU -> 128 -> ReLU -> 128;
// the novelty of a sample is the SUM over the 128 outputs of the squared difference, and the
// predictor takes one Adam step (lr 1e-4) on the mean novelty of each update's batch. Each
// worker has its own RND, never synchronised.

#include <iosfwd>

#include "rl/adam.h"
#include "rl/mlp.h"
#include "rl/mlp_workspace.h"
#include "rl/random.h"
#include "rl/tensor.h"

namespace nsr::rl {

// Sizes and learning rate of an RND.
struct RndSettings {
  int hidden_size = 128;        // width of every layer, outputs included
  float learning_rate = 1e-4f;  // the predictor's Adam
};

// One worker's novelty estimator.
class RandomNetworkDistillation {
 public:
  // Target then predictor initialised from `random` (PyTorch's default), for inputs of
  // `input_size` (the normalised observation) and batches up to `max_batch`.
  RandomNetworkDistillation(int input_size, Eigen::Index max_batch, Random& random,
                            RndSettings settings = {});

  // Novelty n_i = sum_k (target(x_i)_k - predictor(x_i)_k)^2 of each column of `inputs`
  // (input_size x n), written to `novelty` (n). Keeps the pass for `train`.
  void compute_novelty(ConstMatrixRef inputs, VectorRef novelty);
  // One Adam step of the predictor on mean_i n_i over the last `compute_novelty` batch (whose
  // parameters have not changed since). Returns that loss.
  float train();

  // Accessors (tests, checkpoints).
  const Mlp& target() const { return target_; }
  const Mlp& predictor() const { return predictor_; }
  Mlp& predictor() { return predictor_; }
  const Adam& optimizer() const { return adam_; }

  // Binary state (both networks and the optimiser) for checkpoints; `load` throws
  // std::runtime_error on a shape mismatch or a short stream.
  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  Mlp target_;                     // frozen
  Mlp predictor_;                  // trained
  MlpWorkspace target_workspace_;  // passes of the target
  MlpWorkspace predictor_workspace_;
  Adam adam_;                    // the predictor's optimiser
  Matrix difference_;            // target - predictor of the last batch (128 x n)
  Eigen::Index batch_size_ = 0;  // samples in the last batch
};

}  // namespace nsr::rl
