// The one parallel loop (parallel_for.h): every index once on any thread count, the calling
// thread among the workers, the thread count bounded as documented, and an exception thrown in
// a worker reaching the caller.
#include "canyon/parallel/parallel_for.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace canyon::parallel {
namespace {

int Hardware() { return std::max(1, oneapi::tbb::info::default_concurrency()); }

TEST(ParallelFor, ThreadCountIsTheOptionBoundedByTheHardware) {
  EXPECT_EQ(ThreadCount(0), Hardware());
  EXPECT_EQ(ThreadCount(-3), Hardware());
  EXPECT_EQ(ThreadCount(1), 1);
  EXPECT_EQ(ThreadCount(2), std::min(2, Hardware()));
  EXPECT_EQ(ThreadCount(1000), Hardware());
}

TEST(ParallelFor, EveryIndexOnceOnAnyThreadCount) {
  for (const int threads : {1, 2, 4, 0}) {
    for (const std::size_t n : {0u, 1u, 2u, 7u, 1000u}) {
      std::vector<std::atomic<int>> calls(n);
      ParallelFor(n, threads, [&](std::size_t i) { ++calls[i]; });
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(calls[i].load(), 1) << "threads " << threads << " n " << n << " index " << i;
      }
    }
  }
}

TEST(ParallelFor, OneThreadRunsInIndexOrderOnTheCallingThread) {
  std::vector<std::size_t> order;
  const std::thread::id caller = std::this_thread::get_id();
  bool elsewhere = false;
  ParallelFor(50, 1, [&](std::size_t i) {
    order.push_back(i);
    elsewhere = elsewhere || std::this_thread::get_id() != caller;
  });
  ASSERT_EQ(order.size(), 50u);
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
  EXPECT_FALSE(elsewhere);
}

// The calling thread works, and with two threads on a machine that has two, two threads do.
// The calls wait (up to 10 s, once) until a second thread has entered the loop, so the test does
// not depend on a worker being scheduled within some time on a loaded machine: only a loop
// that never runs a body on a second thread fails it.
TEST(ParallelFor, TheCallingThreadWorksAndTwoThreadsAreTwo) {
  std::mutex m;
  std::condition_variable entered;
  std::set<std::thread::id> ids;
  const bool two = Hardware() >= 2;
  bool gave_up = false;  // one wait in vain is enough: a serial loop fails in 10 s, not 400
  ParallelFor(40, 2, [&](std::size_t) {
    std::unique_lock<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
    entered.notify_all();
    if (two && !gave_up) {
      gave_up = !entered.wait_for(lock, std::chrono::seconds(10), [&] { return ids.size() >= 2; });
    }
  });
  EXPECT_TRUE(ids.count(std::this_thread::get_id()));
  EXPECT_LE(ids.size(), 2u);
  if (two) {
    EXPECT_EQ(ids.size(), 2u);
  }
}

TEST(ParallelFor, AnExceptionInAWorkerReachesTheCaller) {
  for (const int threads : {1, 2, 4}) {
    std::atomic<int> calls{0};
    try {
      ParallelFor(200, threads, [&](std::size_t i) {
        ++calls;
        if (i == 37) throw std::runtime_error("index 37 failed");
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      });
      ADD_FAILURE() << "threads " << threads << ": no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "index 37 failed") << "threads " << threads;
    }
    // The loop stops: with one thread nothing after index 37 runs.
    if (threads == 1) {
      EXPECT_EQ(calls.load(), 38);
    }
    EXPECT_LE(calls.load(), 200);
  }
}

// The loop can be entered again after an exception, and from inside a call (nested loops run
// on the same threads, bounded by the outer arena).
TEST(ParallelFor, NestedLoopsAndReuseAfterAnException) {
  EXPECT_THROW(ParallelFor(8, 2, [](std::size_t) { throw std::logic_error("x"); }),
               std::logic_error);
  std::vector<std::vector<int>> out(6, std::vector<int>(5, 0));
  ParallelFor(out.size(), 2, [&](std::size_t i) {
    ParallelFor(out[i].size(), 2, [&](std::size_t j) { out[i][j] = static_cast<int>(10 * i + j); });
  });
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t j = 0; j < out[i].size(); ++j) EXPECT_EQ(out[i][j], static_cast<int>(10 * i + j));
  }
}

}  // namespace
}  // namespace canyon::parallel
