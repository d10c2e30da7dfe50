// Tests of rl/thread_pool: every index runs exactly once per run (index 0 on the caller), the
// first exception of any call is rethrown by run() and the pool stays usable, a pool of one
// thread runs inline, and many consecutive runs work.

#include "rl/thread_pool.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace nsr::rl {
namespace {

// size() counts the caller; fewer than one thread is refused.
TEST(ThreadPoolTest, SizeAndConstructionErrors) {
  EXPECT_EQ(ThreadPool(1).size(), 1);
  EXPECT_EQ(ThreadPool(4).size(), 4);
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
  EXPECT_THROW(ThreadPool(-2), std::invalid_argument);
}

// Each index 0 .. size() - 1 is called exactly once, index 0 on the calling thread, the others
// on other threads; run() returns only after all calls have finished (their writes are visible).
TEST(ThreadPoolTest, RunCallsEveryIndexExactlyOnce) {
  for (int threads : {2, 3, 5}) {
    SCOPED_TRACE(threads);
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> calls(threads);
    std::vector<std::thread::id> ids(threads);
    std::vector<int> written(threads, 0);  // plain writes, read after run()
    pool.run([&](int index) {
      ASSERT_GE(index, 0);
      ASSERT_LT(index, threads);
      calls[index].fetch_add(1);
      ids[index] = std::this_thread::get_id();
      std::this_thread::sleep_for(std::chrono::milliseconds(index == 0 ? 0 : 5));
      written[index] = index + 100;
    });
    for (int i = 0; i < threads; ++i) {
      EXPECT_EQ(calls[i].load(), 1) << "index " << i;
      EXPECT_EQ(written[i], i + 100) << "index " << i;
    }
    EXPECT_EQ(ids[0], std::this_thread::get_id());
    for (int i = 1; i < threads; ++i) EXPECT_NE(ids[i], std::this_thread::get_id());
  }
}

// An exception thrown by a helper's call or by the caller's own call (index 0) comes out of
// run() after every call has finished; the pool then runs further tasks normally.
TEST(ThreadPoolTest, ExceptionsPropagate) {
  ThreadPool pool(3);
  std::atomic<int> finished{0};
  EXPECT_THROW(pool.run([&](int index) {
    if (index == 2) throw std::runtime_error("helper failed");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    finished.fetch_add(1);
  }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 2);  // the other calls completed before run() returned

  EXPECT_THROW(pool.run([](int index) {
    if (index == 0) throw std::logic_error("caller failed");
  }),
               std::logic_error);

  // Every call throws: one of them is rethrown.
  EXPECT_THROW(pool.run([](int) { throw std::out_of_range("all failed"); }), std::out_of_range);

  // Still usable, and a later run does not rethrow an old error.
  std::atomic<int> calls{0};
  EXPECT_NO_THROW(pool.run([&](int) { calls.fetch_add(1); }));
  EXPECT_EQ(calls.load(), 3);
}

// A pool of one thread calls task(0) inline on the caller's thread, exceptions included.
TEST(ThreadPoolTest, SizeOneRunsInline) {
  ThreadPool pool(1);
  std::vector<int> indices;
  std::thread::id id;
  pool.run([&](int index) {
    indices.push_back(index);
    id = std::this_thread::get_id();
  });
  EXPECT_EQ(indices, std::vector<int>{0});
  EXPECT_EQ(id, std::this_thread::get_id());
  EXPECT_THROW(pool.run([](int) { throw std::runtime_error("inline"); }), std::runtime_error);
}

// Thousands of consecutive runs (the learner runs one per update) each call every index once;
// the pool is then destroyed cleanly.
TEST(ThreadPoolTest, ManyConsecutiveRuns) {
  constexpr int kRuns = 3000, kThreads = 3;
  ThreadPool pool(kThreads);
  std::vector<long> sums(kThreads, 0);  // each index writes only its own entry
  long total = 0;
  for (int run = 0; run < kRuns; ++run) {
    pool.run([&](int index) { sums[index] += run; });
    // After each run the caller sees every index's write.
    long now = 0;
    for (long s : sums) now += s;
    total += run * kThreads;
    ASSERT_EQ(now, total) << "run " << run;
  }
  const long expected = long(kRuns) * (kRuns - 1) / 2;
  for (int i = 0; i < kThreads; ++i) EXPECT_EQ(sums[i], expected);
}

// A pool whose threads never ran a task is destroyed cleanly.
TEST(ThreadPoolTest, DestroyWithoutRunning) {
  for (int k = 0; k < 20; ++k) {
    ThreadPool pool(4);
    EXPECT_EQ(pool.size(), 4);
  }
}

}  // namespace
}  // namespace nsr::rl
