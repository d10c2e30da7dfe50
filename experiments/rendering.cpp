// Whether this build has rendering, and the refusals where it has none (see rendering.h).

#include "experiments/rendering.h"

namespace nsr::experiments {

const char* const kNoRenderingReason =
    "this build has no rendering (configured with -DNSR_WITH_RENDER=OFF); reconfigure with "
    "-DNSR_WITH_RENDER=ON to make images and videos";

NoRenderingError::NoRenderingError(const std::string& what)
    : std::runtime_error(what.empty() ? std::string(kNoRenderingReason)
                                      : what + ": " + kNoRenderingReason) {}

void check_config_renderable(const ExperimentConfig& config) {
  if (kRenderingBuilt || config.video_every_epochs <= 0) return;
  const std::string where = config.source_file.empty() ? "" : config.source_file + ": ";
  throw ConfigError(where +
                    "key 'video_every_epochs': " + std::to_string(config.video_every_epochs) +
                    " asks for evaluation videos, but this build has no rendering (configured "
                    "with -DNSR_WITH_RENDER=OFF); set video_every_epochs: 0 to train without "
                    "videos, or reconfigure with -DNSR_WITH_RENDER=ON");
}

}  // namespace nsr::experiments
