// Tests of experiments/published_curves: the published points as read off the published figures
// (a few checked one by one), the curve names that match them, and the source names.

#include "experiments/published_curves.h"

#include <gtest/gtest.h>

#include <vector>

namespace nsr::experiments {
namespace {

TEST(PublishedCurvesTest, PointsAsPublished) {
  // NSR repository: Push at step 2000 (epoch 40), PickAndPlace final as a range.
  const auto push = published_point(PublishedSource::kNsr, "FetchPush", "NSR", 40);
  ASSERT_TRUE(push);
  EXPECT_DOUBLE_EQ(push->low, 0.79);
  EXPECT_DOUBLE_EQ(push->high, 0.79);
  const auto pick = published_point(PublishedSource::kNsr, "FetchPickAndPlace", "NSR", 50);
  ASSERT_TRUE(pick);
  EXPECT_DOUBLE_EQ(pick->low, 0.91);
  EXPECT_DOUBLE_EQ(pick->high, 0.94);
  EXPECT_DOUBLE_EQ(published_point(PublishedSource::kNsr, "FetchPush", "DDPG-HER", 50)->low, 0.77);
  // TianhongDai: DDPG-HER only.
  EXPECT_EQ(published_epochs(PublishedSource::kTianhongDai, "FetchPush", "DDPG-HER"),
            (std::vector<int>{7, 12, 20}));
  EXPECT_DOUBLE_EQ(published_point(PublishedSource::kTianhongDai, "FetchPush", "DDPG-HER", 20)->low,
                   0.97);
  EXPECT_TRUE(published_epochs(PublishedSource::kTianhongDai, "FetchPush", "NSR").empty());
  EXPECT_EQ(published_epochs(PublishedSource::kNsr, "FetchPush", "NSR"),
            (std::vector<int>{10, 20, 30, 40, 50}));
  // No source, no points; no point between the published epochs.
  EXPECT_TRUE(published_epochs(PublishedSource::kNone, "FetchPush", "NSR").empty());
  EXPECT_FALSE(published_point(PublishedSource::kNsr, "FetchPush", "NSR", 41));
  for (const PublishedPoint& point : published_points()) {
    EXPECT_LE(point.low, point.high);
    EXPECT_GE(point.low, 0.0);
    EXPECT_LE(point.high, 1.0);
  }
}

TEST(PublishedCurvesTest, CurveNamesAndSources) {
  EXPECT_TRUE(is_published_curve("NSR", "NSR"));
  EXPECT_TRUE(is_published_curve("nsr", "NSR"));
  EXPECT_TRUE(is_published_curve("none", "DDPG-HER"));
  EXPECT_FALSE(is_published_curve("mean weights", "NSR"));
  EXPECT_FALSE(is_published_curve("DDPG-HER 3x updates", "DDPG-HER"));
  for (const PublishedSource source :
       {PublishedSource::kNone, PublishedSource::kNsr, PublishedSource::kTianhongDai})
    EXPECT_EQ(published_source_named(published_source_name(source)), source);
  EXPECT_FALSE(published_source_named("mujoco"));
}

}  // namespace
}  // namespace nsr::experiments
