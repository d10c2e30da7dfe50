// The published learning curves (see published_curves.h).

#include "experiments/published_curves.h"

#include <algorithm>

namespace nsr::experiments {

namespace {

constexpr PublishedSource kNsr = PublishedSource::kNsr;
constexpr PublishedSource kDai = PublishedSource::kTianhongDai;

}  // namespace

std::optional<PublishedSource> published_source_named(const std::string& name) {
  if (name == "nsr") return PublishedSource::kNsr;
  if (name == "tianhongdai") return PublishedSource::kTianhongDai;
  if (name == "none") return PublishedSource::kNone;
  return std::nullopt;
}

std::string published_source_name(PublishedSource source) {
  switch (source) {
    case PublishedSource::kNsr:
      return "nsr";
    case PublishedSource::kTianhongDai:
      return "tianhongdai";
    case PublishedSource::kNone:
      break;
  }
  return "none";
}

std::string published_source_description(PublishedSource source) {
  switch (source) {
    case PublishedSource::kNsr:
      return "the NSR repository's curves (results/compare_nsr_ddpg.png: 8 workers x 1 rollout, "
             "MuJoCo, gym v1), read off the plot";
    case PublishedSource::kTianhongDai:
      return "TianhongDai's DDPG-HER curves (figures/results.png: 2 rollouts per worker, 8 "
             "workers for Push and Slide, 16 for PickAndPlace, MuJoCo, median of 5 seeds), read "
             "off the plot";
    case PublishedSource::kNone:
      break;
  }
  return "none";
}

const std::vector<PublishedPoint>& published_points() {
  static const std::vector<PublishedPoint> points = {
      // NSR repository, results/compare_nsr_ddpg.png (steps 1000, 1500, 2000, 2450 = epochs 20,
      // 30, 40, 50; Push flat at 0.05-0.14 up to step 1000).
      {kNsr, "FetchPickAndPlace", "NSR", 20, 0.52, 0.52},
      {kNsr, "FetchPickAndPlace", "NSR", 30, 0.69, 0.69},
      {kNsr, "FetchPickAndPlace", "NSR", 50, 0.91, 0.94},
      {kNsr, "FetchPickAndPlace", "DDPG-HER", 20, 0.33, 0.33},
      {kNsr, "FetchPickAndPlace", "DDPG-HER", 30, 0.49, 0.49},
      {kNsr, "FetchPickAndPlace", "DDPG-HER", 50, 0.77, 0.77},
      {kNsr, "FetchPush", "NSR", 10, 0.05, 0.14},
      {kNsr, "FetchPush", "NSR", 20, 0.05, 0.14},
      {kNsr, "FetchPush", "NSR", 30, 0.44, 0.44},
      {kNsr, "FetchPush", "NSR", 40, 0.79, 0.79},
      {kNsr, "FetchPush", "NSR", 50, 0.90, 0.90},
      {kNsr, "FetchPush", "DDPG-HER", 10, 0.05, 0.14},
      {kNsr, "FetchPush", "DDPG-HER", 20, 0.05, 0.14},
      {kNsr, "FetchPush", "DDPG-HER", 30, 0.20, 0.20},
      {kNsr, "FetchPush", "DDPG-HER", 40, 0.42, 0.42},
      {kNsr, "FetchPush", "DDPG-HER", 50, 0.77, 0.77},
      {kNsr, "FetchReach", "NSR", 1, 0.99, 0.99},  // cycle 49
      {kNsr, "FetchReach", "DDPG-HER", 1, 0.92, 0.92},
      // TianhongDai, figures/results.png (DDPG-HER only).
      {kDai, "FetchPush", "DDPG-HER", 7, 0.10, 0.10},
      {kDai, "FetchPush", "DDPG-HER", 12, 0.50, 0.50},
      {kDai, "FetchPush", "DDPG-HER", 20, 0.97, 0.97},
      {kDai, "FetchPickAndPlace", "DDPG-HER", 10, 0.45, 0.45},
      {kDai, "FetchPickAndPlace", "DDPG-HER", 20, 0.75, 0.75},
      {kDai, "FetchPickAndPlace", "DDPG-HER", 30, 0.87, 0.87},
      {kDai, "FetchPickAndPlace", "DDPG-HER", 50, 0.92, 0.92},
      {kDai, "FetchSlide", "DDPG-HER", 37, 0.50, 0.50},
      {kDai, "FetchSlide", "DDPG-HER", 100, 0.65, 0.65},
  };
  return points;
}

bool is_published_curve(const std::string& curve, const std::string& published) {
  if (curve == published) return true;
  if (published == "NSR") return curve == "nsr";
  if (published == "DDPG-HER") return curve == "none";
  return false;
}

std::optional<PublishedPoint> published_point(PublishedSource source, const std::string& task,
                                              const std::string& curve, int epoch) {
  for (const PublishedPoint& point : published_points())
    if (point.source == source && point.task == task && point.epoch == epoch &&
        is_published_curve(curve, point.curve))
      return point;
  return std::nullopt;
}

std::vector<int> published_epochs(PublishedSource source, const std::string& task,
                                  const std::string& curve) {
  std::vector<int> epochs;
  for (const PublishedPoint& point : published_points())
    if (point.source == source && point.task == task && is_published_curve(curve, point.curve))
      epochs.push_back(point.epoch);
  std::sort(epochs.begin(), epochs.end());
  return epochs;
}

}  // namespace nsr::experiments
