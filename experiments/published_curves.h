#pragma once
// The published learning curves that the campaign's results are held against, as numbers read
// off the published figures named below (written into the project as numbers; nothing here is
// read from outside the project at run time).
//
//   NSR repository (ppksigs/NSR_DDPG_HER_for_manipulation, results/compare_nsr_ddpg.png): the
//     paper's protocol, 8 workers x 1 rollout per cycle, 40 updates per cycle, reset rejection
//     0.02, gym v1 envs; curves NSR (`rnd_norm`) and DDPG-HER (`not_used`). Its x axis counts
//     cycles and Push and PickAndPlace are evaluated once per epoch, plotted at epoch x 50, so
//     step 1000 is read here as 20 epochs done, 1500 as 30, 2000 as 40 and the final 2450 as 50
//     (a one-epoch offset at most, below what can be read off the plot). Reach is evaluated after
//     every cycle of its first epoch; cycle 49 is its value after 1 epoch.
//   TianhongDai (TianhongDai/hindsight-experience-replay, figures/results.png): DDPG-HER, 2
//     rollouts per worker per cycle, 50 cycles per epoch, median of 5 seeds; Push with 8
//     workers, PickAndPlace with 16, Slide with 8. Epochs as on his x axis.
// A point read off as a range ("0.05-0.14") has low < high; a single value has low == high.

#include <optional>
#include <string>
#include <vector>

namespace nsr::experiments {

// Which publication a campaign figure is held against.
enum class PublishedSource {
  kNone,         // none: no reference column
  kNsr,          // the NSR repository's curves (the paper's protocol)
  kTianhongDai,  // TianhongDai's DDPG-HER curves (his protocol)
};

// One point of a published curve.
struct PublishedPoint {
  PublishedSource source = PublishedSource::kNone;  // the publication
  std::string task;                                 // e.g. FetchPush
  std::string curve;                                // NSR or DDPG-HER
  int epoch = 0;                                    // epochs done
  double low = 0.0;                                 // the value, or the range read off
  double high = 0.0;
};

// The source named in a campaign file: "nsr", "tianhongdai" or "none"; nullopt otherwise.
std::optional<PublishedSource> published_source_named(const std::string& name);

// The name of `source` as a campaign file writes it ("nsr", "tianhongdai", "none").
std::string published_source_name(PublishedSource source);

// One line saying what `source` is (publication, protocol), for the results tables.
std::string published_source_description(PublishedSource source);

// Every published point, by source, task, curve and epoch.
const std::vector<PublishedPoint>& published_points();

// Whether the run curve `curve` (a label such as "NSR" or "DDPG-HER", or a bare method name,
// "nsr" or "none") is the published curve `published` (NSR or DDPG-HER).
bool is_published_curve(const std::string& curve, const std::string& published);

// The point of `source` for `task`, the run curve `curve` (is_published_curve) and `epoch`.
std::optional<PublishedPoint> published_point(PublishedSource source, const std::string& task,
                                              const std::string& curve, int epoch);

// The epochs at which `source` has a point for `task` and `curve`, increasing.
std::vector<int> published_epochs(PublishedSource source, const std::string& task,
                                  const std::string& curve);

}  // namespace nsr::experiments
