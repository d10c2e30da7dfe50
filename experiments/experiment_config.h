#pragma once
// An experiment as a researcher writes it: a YAML file of flat keys (see experiments/README.md
// for every key), which may include a base config (`base: FILE`, relative to the including
// file; the including file's keys win), plus Hydra-style `key=value` overrides from the command
// line. Unknown keys, wrong types and out-of-range values are errors naming the key, the file
// and the line (or the override).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/trainer_settings.h"
#include "sim/printable_text.h"

namespace nsr::experiments {

// A config that cannot be used; what() is one line: "FILE:LINE: key 'K': what is wrong" (or
// "override 'K=V': ..." for a command-line override).
class ConfigError : public std::runtime_error {
 public:
  // `what` with its control characters escaped (quoted values may hold them), so one line.
  explicit ConfigError(const std::string& what) : std::runtime_error(sim::printable_text(what)) {}
};

// Every setting of a run. Defaults are the NSR reference protocol (the loop, hyperparameters,
// exploration, reset rejection and evaluation of ppksigs/NSR_DDPG_HER_for_manipulation's main.py
// and agent.py; docs/learner.md) on FetchPush with one worker.
struct ExperimentConfig {
  // ------------------------------------------------------------------ what and where
  std::string name = "experiment";  // `name`: runs go to <runs_dir>/<name>/seed<seed>/
  std::string runs_dir = "runs";    // `runs_dir` (relative to the working directory)
  std::string task = "FetchPush";   // `task`: a sim task id (FetchReach, FetchPushDense, ...)
  std::string method = "nsr";  // `method`: none|nsr|nsr_zscore|mean|random|random_scalar|counts
  std::string label;           // `label`: the curve's name in plots (empty: the method)
  std::uint64_t seed = 0;      // `seed`
  // ------------------------------------------------------------------ the loop
  int workers = 1;                        // `workers`: in-process workers (per MPI process)
  int rollouts_per_worker = 1;            // `rollouts_per_worker`
  int epochs = 50;                        // `epochs`
  int cycles_per_epoch = 50;              // `cycles_per_epoch`
  int updates_per_cycle = 40;             // `updates_per_cycle` (80, 120, 200: repeated updates)
  int batch_size = 256;                   // `batch_size` (per worker)
  std::int64_t buffer_size = 700000;      // `buffer_size`: transitions per worker
  std::string buffer_overwrite = "fifo";  // `buffer_overwrite`: fifo|random
  int replay_k = 4;                       // `replay_k`
  // ------------------------------------------------------------------ learning
  double actor_lr = 1e-3;     // `actor_lr`
  double critic_lr = 1e-3;    // `critic_lr`
  double rnd_lr = 1e-4;       // `rnd_lr`
  double gamma = 0.98;        // `gamma`
  double tau = 0.05;          // `tau`: target <- tau online + (1 - tau) target
  double action_l2 = 1.0;     // `action_l2`
  int hidden_size = 256;      // `hidden_size`
  int hidden_layers = 3;      // `hidden_layers`
  int rnd_hidden_size = 128;  // `rnd_hidden_size`
  double noise_eps = 0.2;     // `noise_eps`
  double random_eps = 0.3;    // `random_eps`
  double weight_bias = 1.0;   // `weight_bias`
  double weight_min = 1.0;    // `weight_min`
  double weight_max = 3.0;    // `weight_max`
  // ------------------------------------------------------------------ evaluation
  int evaluation_episodes = 10;                  // `evaluation_episodes` (per worker)
  int evaluate_every_cycle_epochs = 0;           // `evaluate_every_cycle_epochs` (FetchReach: 1)
  std::optional<double> reset_rejection = 0.02;  // `reset_rejection` (null: none)
  // ------------------------------------------------------------------ running
  int threads = 1;                  // `threads` of this process
  int checkpoint_every_epochs = 1;  // `checkpoint_every_epochs` (a checkpoint also at the end
                                    // and on Ctrl-C)
  bool checkpoint_buffers = true;   // `checkpoint_buffers`: replay buffers in checkpoints
                                    // (needed for a bit-identical resume)

  // ------------------------------------------------------------------ videos
  int video_every_epochs = 0;  // `video_every_epochs`: an evaluation video after every
                               // this many epochs (0: none), videos/rl-video-episode-<i>.mp4
  int video_episodes = 1;      // `video_episodes`: episodes per video
  std::string video_camera = "default";  // `video_camera`: default|front|side|top, or a
                                         // comma-separated list of them (one video each)
  bool video_caption = false;            // `video_caption`: task, episode, step and success
                                         // drawn on every frame
  bool video_required = true;            // `video_required`: a rendering or encoding failure stops
                                         // training (false: a warning, and training goes on)

  // Where this config came from (the top file), for messages.
  std::string source_file;

  // Field-by-field equality (source_file included).
  friend bool operator==(const ExperimentConfig&, const ExperimentConfig&) = default;
};

// The keys a config may have, in the order of `to_yaml`: every field but source_file (a file
// may also have the key `base`, which is not listed).
const std::vector<std::string>& experiment_config_keys();

// Reads `path` (and its bases), then applies `overrides` ("key=value", value in YAML syntax) in
// order, then checks every value. Throws ConfigError.
ExperimentConfig load_experiment_config(const std::string& path,
                                        const std::vector<std::string>& overrides = {});
// Applies one override to a config and checks the key's own range (checks across keys, such as
// weight_min <= weight_max, are validate's, so that overrides may be applied in any order).
// Throws ConfigError ("override 'K=V': ...") and then leaves `config` as it was.
void apply_override(ExperimentConfig& config, const std::string& override_text);
// Checks every value's range (and that task and method are known). Throws ConfigError naming
// the key and `where` (e.g. the file).
void validate(const ExperimentConfig& config, const std::string& where);

// The resolved config as YAML: every key, one per line, in experiment_config_keys() order;
// load_experiment_config of it gives the same config back.
std::string to_yaml(const ExperimentConfig& config);

// The learner's settings of this experiment (every field mapped; validates first and throws
// ConfigError naming config.source_file).
rl::TrainerSettings to_trainer_settings(const ExperimentConfig& config);

}  // namespace nsr::experiments
