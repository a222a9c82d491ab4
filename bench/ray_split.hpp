// How the bench splits a batch of rays over threads when it, not the
// library, owns the loop (Embree's tracers, one-ray-at-a-time calls): a
// oneTBB arena of the requested size and the same grain as rtaccel's own
// batches (src/batch.hpp), so both sides are split alike.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstddef>

namespace rtaccel::bench {

// The same grain as rtaccel's own batches (src/batch.hpp).
inline constexpr std::size_t kRaysPerTask = 256;

// Calls trace_range(begin, end) over [0, count): once on the calling thread
// for one thread or a single task's worth of rays, else in tasks of at most
// kRaysPerTask rays on `threads` threads (0: all hardware threads).
template <class RangeFunction>
void for_each_ray(unsigned threads, std::size_t count, RangeFunction&& trace_range) {
  if (threads == 1 || count <= kRaysPerTask) {
    trace_range(std::size_t{0}, count);
    return;
  }
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : int(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kRaysPerTask),
                      [&](const tbb::blocked_range<std::size_t>& range) { trace_range(range.begin(), range.end()); });
  });
}

}  // namespace rtaccel::bench
