#include "experiments/trained_policy.h"

#include <stdexcept>

#include "experiments/run_folder.h"
#include "rl/checkpoint.h"
#include "sim/fetch_env.h"

namespace nsr::experiments {

TrainedPolicy load_trained_policy(const std::filesystem::path& checkpoint_or_folder) {
  std::filesystem::path checkpoint = checkpoint_or_folder;
  if (std::filesystem::is_directory(checkpoint))
    checkpoint = RunFolder(checkpoint).checkpoint_file();
  if (!std::filesystem::exists(checkpoint))
    throw std::runtime_error(checkpoint.string() + ": no such checkpoint");
  TrainedPolicy policy;
  // A bare file name's run folder is the working directory (named ".", not "").
  const std::filesystem::path folder =
      checkpoint.has_parent_path() ? checkpoint.parent_path() : std::filesystem::path(".");
  policy.config = RunFolder(folder).load_config();
  policy.config.threads = 1;
  const std::string task = policy.config.task;
  policy.trainer = std::make_unique<rl::Trainer>(
      to_trainer_settings(policy.config), [&task](int) { return sim::make_fetch_env(task); });
  rl::read_checkpoint(checkpoint.string(), *policy.trainer);
  return policy;
}

}  // namespace nsr::experiments
