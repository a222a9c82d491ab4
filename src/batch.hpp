// Splits a batch of rays across a oneTBB thread pool. Each ray is traced on
// its own, so the results are the same for every thread count.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/traverse.hpp"
#include "rtaccel/geometry.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel::detail {

// Rays per task: large enough to amortize scheduling, small enough to balance
// rays of very different cost.
inline constexpr std::size_t kRaysPerTask = 256;

template <class RayFunction>
void for_each_ray_parallel(unsigned threads, std::size_t count, RayFunction&& trace_range) {
  if (threads == 1 || count <= kRaysPerTask) {
    trace_range(std::size_t{0}, count);
    return;
  }
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kRaysPerTask),
                      [&](const tbb::blocked_range<std::size_t>& range) { trace_range(range.begin(), range.end()); });
  });
}

// Runs body() in an arena of `threads` threads (0: every hardware thread),
// or on the calling thread when threads is 1; body() runs parallel loops
// with for_each_range_in_arena.
template <class Body>
void run_in_arena(unsigned threads, Body&& body) {
  if (threads == 1) {
    body();
    return;
  }
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : static_cast<int>(threads));
  arena.execute(body);
}

// trace_range(begin, end) over [0, count) in ranges of about rays_per_task,
// in the current arena; on the calling thread alone when !parallel.
template <class RangeFunction>
void for_each_range_in_arena(bool parallel, std::size_t count, std::size_t rays_per_task,
                             RangeFunction&& trace_range) {
  if (!parallel || count <= rays_per_task) {
    trace_range(std::size_t{0}, count);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, rays_per_task),
                    [&](const tbb::blocked_range<std::size_t>& range) { trace_range(range.begin(), range.end()); });
}

inline void check_batch_sizes(std::size_t rays, std::size_t results) {
  if (rays != results)
    throw std::invalid_argument("batch query: " + std::to_string(rays) + " rays but room for " +
                                std::to_string(results) + " results");
}

// Runs body.template operator()<Test>() with the chosen triangle test: the
// choice is made once per batch, the per-ray code is specialized for it.
template <class Body>
void with_triangle_test(TriangleTest test, Body&& body) {
  if (test == TriangleTest::moller_trumbore) {
    body.template operator()<MollerTrumboreTest>();
  } else {
    body.template operator()<WatertightTest>();
  }
}

}  // namespace rtaccel::detail
