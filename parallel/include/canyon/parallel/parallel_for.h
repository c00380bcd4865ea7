// The one parallel loop of canyon's libraries (docs/decisions/0013-one-parallel-loop.md): the
// indices 0..n-1 run on a bounded number of threads by oneTBB. The `threads` option of the
// callers (SimulationOptions, ErrorMapOptions, ComputeSkymasks, RunOptions) keeps its meaning:
// the threads that work, the calling one among them, 0 for the hardware's (ThreadCount).
//
// Determinism is the caller's part and is easy to keep: every call writes only its own,
// pre-sized output slot and reads shared state only, so the result is the same bytes for any
// thread count and any schedule. Nothing here reduces across threads.
#pragma once

#include <algorithm>
#include <cstddef>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

namespace canyon::parallel {

// The threads a `threads` option stands for: itself when > 0, else the hardware's (oneTBB's
// default concurrency, which honours the process's CPU affinity mask); at most the hardware's,
// since oneTBB starts no more workers than that (and more would only share the same cores).
inline int ThreadCount(int threads) {
  const int hardware = std::max(1, oneapi::tbb::info::default_concurrency());
  return threads > 0 ? std::min(threads, hardware) : hardware;
}

// Calls body(i) once for every i in [0, n) on at most ThreadCount(threads) threads, the calling
// thread among them, and returns when every call has returned. With one thread (or n <= 1) the
// calls run on the calling thread, in index order, without oneTBB.
//
// An exception thrown by a call reaches the caller: the first one is rethrown once the calls
// already running have returned; indices not yet started are not run.
//
// The order of the calls and the thread that runs each are not specified. Indices are handed
// out one at a time: a call should be a sizeable piece of work (a batch of points, a receiver).
template <typename Body>
void ParallelFor(std::size_t n, int threads, const Body& body) {
  const std::size_t count = std::min<std::size_t>(static_cast<std::size_t>(ThreadCount(threads)), n);
  if (count <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  oneapi::tbb::task_arena arena(static_cast<int>(count));
  arena.execute([&] {
    oneapi::tbb::parallel_for(
        oneapi::tbb::blocked_range<std::size_t>(0, n, 1),
        [&](const oneapi::tbb::blocked_range<std::size_t>& range) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) body(i);
        },
        oneapi::tbb::simple_partitioner());
  });
}

}  // namespace canyon::parallel
