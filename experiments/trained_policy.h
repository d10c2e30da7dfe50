#pragma once
// A trained run's deterministic policy, loaded from its checkpoint: the run folder's config
// builds the trainer (its workers' envs included), the checkpoint restores its state. Used by
// `nsr eval` and `nsr render`.

#include <filesystem>
#include <memory>

#include "experiments/experiment_config.h"
#include "rl/trainer.h"

namespace nsr::experiments {

// The run's config and its restored trainer (act() is the policy).
struct TrainedPolicy {
  ExperimentConfig config;
  std::unique_ptr<rl::Trainer> trainer;
};

// Loads the policy of `checkpoint`, a checkpoint file in a run folder or the run folder itself
// (its checkpoint.ckpt). The trainer runs on one thread. Throws std::runtime_error when there
// is no such checkpoint or it does not fit the run's config, ConfigError for a bad config.yaml.
TrainedPolicy load_trained_policy(const std::filesystem::path& checkpoint);

}  // namespace nsr::experiments
