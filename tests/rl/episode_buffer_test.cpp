// Tests of EpisodeBuffer: what is stored comes back, FIFO and random overwrite once full, the
// recent-store record, shape checks, memory near the raw float size, no allocation when
// storing, and checkpoints.

#include "rl/episode_buffer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/rl/allocation_counter.h"

namespace nsr::rl {
namespace {

constexpr int kObs = 5, kGoal = 3, kAction = 2, kSteps = 4;

// An episode whose every value encodes (tag, field, row, step), so mix-ups show.
Episode make_episode(int tag) {
  Episode episode(kObs, kGoal, kAction, kSteps);
  for (int t = 0; t <= kSteps; ++t) {
    for (int i = 0; i < kObs; ++i) episode.observations(i, t) = float(1000 * tag + 10 * t + i);
    for (int i = 0; i < kGoal; ++i)
      episode.achieved_goals(i, t) = float(1000 * tag + 100 + 10 * t + i);
  }
  for (int i = 0; i < kGoal; ++i) episode.desired_goal(i) = float(1000 * tag + 500 + i);
  for (int t = 0; t < kSteps; ++t)
    for (int i = 0; i < kAction; ++i) episode.actions(i, t) = float(1000 * tag + 700 + 10 * t + i);
  return episode;
}

// Whether slot e of the buffer holds exactly `episode`.
void expect_holds(const EpisodeBuffer& buffer, int e, const Episode& episode) {
  SCOPED_TRACE("slot " + std::to_string(e));
  EXPECT_TRUE(buffer.observations(e) == episode.observations);
  EXPECT_TRUE(buffer.achieved_goals(e) == episode.achieved_goals);
  EXPECT_TRUE(buffer.desired_goal(e) == episode.desired_goal);
  EXPECT_TRUE(buffer.actions(e) == episode.actions);
  for (int t = 0; t <= kSteps; ++t) {
    EXPECT_TRUE(buffer.observation(e, t) == episode.observations.col(t));
    EXPECT_TRUE(buffer.achieved_goal(e, t) == episode.achieved_goals.col(t));
  }
  for (int t = 0; t < kSteps; ++t) EXPECT_TRUE(buffer.action(e, t) == episode.actions.col(t));
}

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

TEST(EpisodeBuffer, CapacityIsTransitionsOverSteps) {
  EpisodeBuffer buffer(25, 3, 4, 50, 700000);
  EXPECT_EQ(buffer.capacity_episodes(), 14000);  // the NSR reference's 7e5 // 50
  EXPECT_EQ(buffer.steps_per_episode(), 50);
  EXPECT_EQ(buffer.size_episodes(), 0);
  EXPECT_EQ(buffer.policy(), OverwritePolicy::kFifo);
  EpisodeBuffer uneven(kObs, kGoal, kAction, kSteps, 11);  // 11 // 4 = 2
  EXPECT_EQ(uneven.capacity_episodes(), 2);
}

TEST(EpisodeBuffer, RejectsBadSizes) {
  EXPECT_THROW(EpisodeBuffer(0, 3, 4, 50, 1000), std::invalid_argument);
  EXPECT_THROW(EpisodeBuffer(25, 0, 4, 50, 1000), std::invalid_argument);
  EXPECT_THROW(EpisodeBuffer(25, 3, 0, 50, 1000), std::invalid_argument);
  EXPECT_THROW(EpisodeBuffer(25, 3, 4, 0, 1000), std::invalid_argument);
  EXPECT_THROW(EpisodeBuffer(25, 3, 4, 50, 49), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Storing and reading back
// ---------------------------------------------------------------------------------------------

TEST(EpisodeBuffer, StoredEpisodesComeBack) {
  EpisodeBuffer buffer(kObs, kGoal, kAction, kSteps, 10 * kSteps);
  const Episode a = make_episode(1), b = make_episode(2);
  EXPECT_EQ(buffer.store(a), 0);
  EXPECT_EQ(buffer.store(b), 1);
  EXPECT_EQ(buffer.size_episodes(), 2);
  EXPECT_EQ(buffer.size_transitions(), 2 * kSteps);
  EXPECT_EQ(buffer.stores_total(), 2);
  expect_holds(buffer, 0, a);
  expect_holds(buffer, 1, b);
  Episode copy;
  buffer.copy_episode(1, copy);
  EXPECT_TRUE(copy.observations == b.observations);
  EXPECT_TRUE(copy.actions == b.actions);
}

TEST(EpisodeBuffer, RawPointerStoreEqualsEpisodeStore) {
  EpisodeBuffer buffer(kObs, kGoal, kAction, kSteps, 10 * kSteps);
  const Episode a = make_episode(3);
  buffer.store(a.observations.data(), a.achieved_goals.data(), a.desired_goal.data(),
               a.actions.data());
  expect_holds(buffer, 0, a);
  EXPECT_THROW(
      buffer.store(nullptr, a.achieved_goals.data(), a.desired_goal.data(), a.actions.data()),
      std::invalid_argument);
}

TEST(EpisodeBuffer, RejectsWrongShapesAndIndices) {
  EpisodeBuffer buffer(kObs, kGoal, kAction, kSteps, 10 * kSteps);
  EXPECT_THROW(buffer.store(Episode(kObs + 1, kGoal, kAction, kSteps)), std::invalid_argument);
  EXPECT_THROW(buffer.store(Episode(kObs, kGoal + 1, kAction, kSteps)), std::invalid_argument);
  EXPECT_THROW(buffer.store(Episode(kObs, kGoal, kAction + 1, kSteps)), std::invalid_argument);
  EXPECT_THROW(buffer.store(Episode(kObs, kGoal, kAction, kSteps + 1)), std::invalid_argument);
  EXPECT_EQ(buffer.size_episodes(), 0);
  buffer.store(make_episode(0));
  EXPECT_THROW(buffer.observation(1, 0), std::out_of_range);
  EXPECT_THROW(buffer.observation(0, kSteps + 1), std::out_of_range);
  EXPECT_NO_THROW(buffer.achieved_goal(0, kSteps));
  EXPECT_THROW(buffer.action(0, kSteps), std::out_of_range);
  EXPECT_THROW(buffer.desired_goal(-1), std::out_of_range);
}

// ---------------------------------------------------------------------------------------------
// Overwriting
// ---------------------------------------------------------------------------------------------

TEST(EpisodeBuffer, FifoReplacesTheOldest) {
  EpisodeBuffer buffer(kObs, kGoal, kAction, kSteps, 3 * kSteps);
  std::vector<int> slots;
  for (int k = 0; k < 7; ++k) slots.push_back(buffer.store(make_episode(k)));
  EXPECT_EQ(slots, (std::vector<int>{0, 1, 2, 0, 1, 2, 0}));
  EXPECT_EQ(buffer.size_episodes(), 3);
  EXPECT_TRUE(buffer.full());
  EXPECT_EQ(buffer.stores_total(), 7);
  expect_holds(buffer, 0, make_episode(6));
  expect_holds(buffer, 1, make_episode(4));
  expect_holds(buffer, 2, make_episode(5));
  // The most recent stores, newest first.
  EXPECT_EQ(buffer.recent_slot(0), 0);
  EXPECT_EQ(buffer.recent_slot(1), 2);
  EXPECT_EQ(buffer.recent_slot(2), 1);
  EXPECT_THROW(buffer.recent_slot(3), std::out_of_range);
}

TEST(EpisodeBuffer, RecentSlotsBeforeFull) {
  EpisodeBuffer buffer(kObs, kGoal, kAction, kSteps, 5 * kSteps);
  EXPECT_THROW(buffer.recent_slot(0), std::out_of_range);
  buffer.store(make_episode(0));
  buffer.store(make_episode(1));
  EXPECT_EQ(buffer.recent_slot(0), 1);
  EXPECT_EQ(buffer.recent_slot(1), 0);
  EXPECT_THROW(buffer.recent_slot(2), std::out_of_range);
  buffer.clear();
  EXPECT_EQ(buffer.size_episodes(), 0);
  EXPECT_EQ(buffer.store(make_episode(2)), 0);
}

TEST(EpisodeBuffer, RandomOverwriteReplacesAUniformSlotOnceFull) {
  constexpr int kCapacity = 4;
  EpisodeBuffer buffer(kObs, kGoal, kAction, kSteps, kCapacity * kSteps,
                       OverwritePolicy::kRandomOverwrite);
  // Filling needs no random stream and goes in order.
  for (int k = 0; k < kCapacity; ++k) EXPECT_EQ(buffer.store(make_episode(k)), k);
  EXPECT_THROW(buffer.store(make_episode(9)), std::invalid_argument);
  EXPECT_EQ(buffer.stores_total(), kCapacity);

  // Once full, the slot is uniform_int(capacity) of the given stream.
  Random rng(7), replay(7);
  std::vector<int> counts(kCapacity, 0);
  for (int k = 0; k < 4000; ++k) {
    const int slot = buffer.store(make_episode(10 + k % 5), &rng);
    EXPECT_EQ(slot, replay.uniform_int(kCapacity));
    ++counts[slot];
  }
  for (int count : counts) EXPECT_NEAR(count, 1000, 150);
  EXPECT_EQ(buffer.size_episodes(), kCapacity);
  // The last store is where recent_slot(0) says.
  expect_holds(buffer, buffer.recent_slot(0), make_episode(10 + 3999 % 5));
}

TEST(EpisodeBuffer, StoringAllocatesNothing) {
  EpisodeBuffer fifo(25, 3, 4, 50, 20 * 50);
  EpisodeBuffer random(25, 3, 4, 50, 20 * 50, OverwritePolicy::kRandomOverwrite);
  const Episode episode(25, 3, 4, 50);
  Random rng(1);
  const long before = test_support::heap_allocations();
  for (int k = 0; k < 50; ++k) {
    fifo.store(episode);
    random.store(episode, &rng);
  }
  EXPECT_EQ(test_support::heap_allocations() - before, 0);
  // The counting works: copying an episode out allocates.
  Episode copy;
  fifo.copy_episode(0, copy);
  EXPECT_GT(test_support::heap_allocations() - before, 0);
  EXPECT_EQ(copy.observations.cols(), 51);
}

// ---------------------------------------------------------------------------------------------
// Memory
// ---------------------------------------------------------------------------------------------

TEST(EpisodeBuffer, MillionTransitionPushBufferStaysNearTheRawSize) {
  constexpr int kPushObs = 25, kPushGoal = 3, kPushAction = 4, T = 50;
  const std::size_t bytes_before = test_support::heap_bytes_requested();
  EpisodeBuffer buffer(kPushObs, kPushGoal, kPushAction, T, 1000000);
  const std::size_t bytes_allocated = test_support::heap_bytes_requested() - bytes_before;
  const std::size_t episodes = 1000000 / T;
  const std::size_t raw =
      episodes * ((T + 1) * (kPushObs + kPushGoal) + kPushGoal + T * kPushAction) * 4;
  EXPECT_EQ(buffer.capacity_episodes(), int(episodes));
  EXPECT_EQ(buffer.raw_bytes(), raw);
  EXPECT_LE(double(buffer.memory_bytes()), 1.1 * double(raw));
  // What the constructor really took from the heap, and that memory_bytes() accounts for it.
  EXPECT_LE(double(bytes_allocated), 1.1 * double(raw));
  EXPECT_GE(bytes_allocated, raw);  // the counting works
  EXPECT_GE(buffer.memory_bytes(), bytes_allocated);
  EXPECT_GE(double(buffer.memory_bytes()), 0.99 * double(bytes_allocated));
}

// ---------------------------------------------------------------------------------------------
// Checkpoints
// ---------------------------------------------------------------------------------------------

TEST(EpisodeBuffer, SaveAndLoadRestoreEpisodesAndBookkeeping) {
  EpisodeBuffer original(kObs, kGoal, kAction, kSteps, 3 * kSteps);
  for (int k = 0; k < 5; ++k) original.store(make_episode(k));
  std::stringstream stream;
  original.save(stream);

  EpisodeBuffer restored(kObs, kGoal, kAction, kSteps, 3 * kSteps);
  restored.store(make_episode(42));  // replaced by the load
  restored.load(stream);
  EXPECT_EQ(restored.size_episodes(), 3);
  EXPECT_EQ(restored.stores_total(), 5);
  for (int e = 0; e < 3; ++e) {
    Episode expected;
    original.copy_episode(e, expected);
    expect_holds(restored, e, expected);
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(restored.recent_slot(i), original.recent_slot(i));
  // Both go on replacing the same slots.
  EXPECT_EQ(restored.store(make_episode(6)), original.store(make_episode(6)));
}

TEST(EpisodeBuffer, SaveAndLoadAPartlyFilledBuffer) {
  EpisodeBuffer original(kObs, kGoal, kAction, kSteps, 10 * kSteps);
  original.store(make_episode(1));
  std::stringstream stream;
  original.save(stream);
  EpisodeBuffer restored(kObs, kGoal, kAction, kSteps, 10 * kSteps);
  restored.load(stream);
  EXPECT_EQ(restored.size_episodes(), 1);
  expect_holds(restored, 0, make_episode(1));
}

TEST(EpisodeBuffer, LoadNamesWhatDiffers) {
  EpisodeBuffer original(kObs, kGoal, kAction, kSteps, 3 * kSteps);
  original.store(make_episode(1));
  std::stringstream stream;
  original.save(stream);
  const std::string record = stream.str();

  const auto message_of = [&](EpisodeBuffer& target, const std::string& bytes) -> std::string {
    std::istringstream in(bytes);
    try {
      target.load(in);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no exception";
  };
  EpisodeBuffer other_obs(kObs + 1, kGoal, kAction, kSteps, 3 * kSteps);
  EXPECT_NE(message_of(other_obs, record).find("observation size"), std::string::npos);
  EpisodeBuffer other_goal(kObs, kGoal + 1, kAction, kSteps, 3 * kSteps);
  EXPECT_NE(message_of(other_goal, record).find("goal size"), std::string::npos);
  EpisodeBuffer other_action(kObs, kGoal, kAction + 1, kSteps, 3 * kSteps);
  EXPECT_NE(message_of(other_action, record).find("action size"), std::string::npos);
  EpisodeBuffer other_steps(kObs, kGoal, kAction, kSteps + 1, 3 * (kSteps + 1));
  EXPECT_NE(message_of(other_steps, record).find("steps per episode"), std::string::npos);
  EpisodeBuffer other_capacity(kObs, kGoal, kAction, kSteps, 4 * kSteps);
  EXPECT_NE(message_of(other_capacity, record).find("capacity"), std::string::npos);
  EpisodeBuffer other_policy(kObs, kGoal, kAction, kSteps, 3 * kSteps,
                             OverwritePolicy::kRandomOverwrite);
  EXPECT_NE(message_of(other_policy, record).find("policy"), std::string::npos);
  // A mismatch leaves the target as it was.
  other_policy.store(make_episode(5));
  message_of(other_policy, record);
  EXPECT_EQ(other_policy.size_episodes(), 1);
  expect_holds(other_policy, 0, make_episode(5));

  EpisodeBuffer truncated(kObs, kGoal, kAction, kSteps, 3 * kSteps);
  EXPECT_NE(message_of(truncated, record.substr(0, record.size() - 1)).find("truncated"),
            std::string::npos);
  EXPECT_EQ(truncated.size_episodes(), 0);
  EXPECT_NE(message_of(truncated, "garbage, not a buffer").find("not an episode buffer"),
            std::string::npos);
}

}  // namespace
}  // namespace nsr::rl
