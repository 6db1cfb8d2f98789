#include "rsd/core/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>

namespace rsd::core {
namespace {

TEST(ThreadPool, RunsEveryIterationOnceAcrossManyLoops) {
  ThreadPool pool(3);
  for (int n : {0, 1, 2, 3, 7, 100}) {
    std::vector<std::atomic<int>> hits(n);
    pool.ParallelFor(n, [&](int i) { hits[i]++; });
    for (int i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << "n=" << n << " i=" << i;
  }
}

TEST(ThreadPool, UsesSeveralThreadsAndSingleThreadRunsInline) {
  ThreadPool pool(2);
  std::mutex mutex;
  std::set<std::thread::id> ids;
  pool.ParallelFor(2, [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::lock_guard<std::mutex> lock(mutex);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids.size(), 2u);
  ThreadPool inline_pool(1);
  std::thread::id seen;
  inline_pool.ParallelFor(1, [&](int) { seen = std::this_thread::get_id(); });
  EXPECT_EQ(seen, std::this_thread::get_id());
}

TEST(ThreadPool, RethrowsAnIterationsException) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.ParallelFor(10, [](int i) {
    if (i == 7) throw std::runtime_error("boom");
  }), std::runtime_error);
  std::atomic<int> count{0};  // iterations run on two threads at once: a plain int would be a data race
  pool.ParallelFor(4, [&](int) { ++count; });  // the pool is still usable after the exception
  EXPECT_EQ(count.load(), 4);
}

}  // namespace
}  // namespace rsd::core
