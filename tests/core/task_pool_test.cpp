// TaskPool: every index runs exactly once, results do not depend on the thread count, errors come back as
// the lowest failing index's, nested loops run serially instead of deadlocking.

#include "clothsense/core/task_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>

#include "clothsense/core/error.hpp"
#include "clothsense/core/rng.hpp"

namespace clothsense::core {
namespace {

// A seeded computation per index, heavy enough that the threads interleave.
double work_of(std::size_t i) {
  Rng rng(derive_seed(42, i));
  double s = 0;
  for (int k = 0; k < 2000; ++k) s += rng.normal();
  return s;
}

TEST(TaskPool, EveryIndexRunsOnceAndResultsMatchOneThread) {
  const std::size_t n = 257;
  std::vector<double> serial(n);
  parallel_for(nullptr, n, [&](std::size_t i) { serial[i] = work_of(i); });
  for (int threads : {1, 2, 3, 8}) {
    TaskPool pool(threads);
    std::vector<double> out(n, 0.0);
    std::vector<std::atomic<int>> runs(n);
    for (auto& r : runs) r = 0;
    pool.for_each(n, [&](std::size_t i) {
      out[i] = work_of(i);
      ++runs[i];
    });
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(runs[i].load(), 1) << "index " << i << ", " << threads << " threads";
      EXPECT_EQ(out[i], serial[i]) << "index " << i << ", " << threads << " threads";
    }
  }
}

TEST(TaskPool, UsesMoreThanOneThread) {
  TaskPool pool(2);
  std::mutex m;
  std::set<std::thread::id> ids;
  std::atomic<int> arrived{0};
  // Each of the first two iterations waits until both have started: only possible on two threads.
  pool.for_each(2, [&](std::size_t) {
    ++arrived;
    while (arrived.load() < 2) std::this_thread::yield();
    std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids.size(), 2u);
}

TEST(TaskPool, OnDoneCountsUpOneCallAtATime) {
  TaskPool pool(3);
  std::vector<std::size_t> counts;
  pool.for_each(50, [](std::size_t i) { (void)work_of(i); }, [&](std::size_t done) { counts.push_back(done); });
  ASSERT_EQ(counts.size(), 50u);
  for (std::size_t k = 0; k < counts.size(); ++k) EXPECT_EQ(counts[k], k + 1);
}

TEST(TaskPool, RethrowsTheLowestFailingIndexAndStaysUsable) {
  TaskPool pool(2);
  try {
    pool.for_each(40, [](std::size_t i) {
      if (i == 7 || i == 30) throw Error("item " + std::to_string(i), "failed");
    });
    FAIL() << "no exception";
  } catch (const Error& e) {
    // Index 30 may or may not have run before the loop stopped; 7 always does, and is the lower.
    EXPECT_NE(std::string(e.what()).find("item 7"), std::string::npos) << e.what();
  }
  std::atomic<int> count{0};
  pool.for_each(10, [&](std::size_t) { ++count; });
  EXPECT_EQ(count.load(), 10);
}

TEST(TaskPool, AThrowingProgressCallbackStopsTheLoopOnTheCallersThread) {
  TaskPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.for_each(
                   1000, [&](std::size_t) { ++ran; },
                   [](std::size_t done) {
                     if (done == 3) throw Error("progress", "interrupted");
                   }),
               Error);
  EXPECT_LT(ran.load(), 1000);
}

TEST(TaskPool, NestedLoopsRunSeriallyWithoutDeadlock) {
  TaskPool pool(2);
  std::vector<int> sums(6, 0);
  pool.for_each(6, [&](std::size_t i) {
    int s = 0;
    pool.for_each(100, [&](std::size_t k) { s += static_cast<int>(k); });  // serial: no data race on s
    sums[i] = s;
  });
  for (int s : sums) EXPECT_EQ(s, 4950);
}

TEST(TaskPool, RefusesAbsurdThreadCounts) {
  EXPECT_THROW(TaskPool(0), Error);
  EXPECT_THROW(TaskPool(-3), Error);
  EXPECT_THROW(TaskPool(100000), Error);
  EXPECT_GE(hardware_threads(), 1);
}

}  // namespace
}  // namespace clothsense::core
