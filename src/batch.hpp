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

inline void check_batch_sizes(std::size_t rays, std::size_t results) {
  if (rays != results)
    throw std::invalid_argument("batch query: " + std::to_string(rays) + " rays but room for " +
                                std::to_string(results) + " results");
}

// Closest-hit, any-hit and counting batches over any structure with inline
// intersect<Test>(ray[, counters]) -> Hit and occluded<Test>(ray) -> bool.
template <class Test, class Structure>
void intersect_batch(const Structure& structure, unsigned threads, std::span<const Ray> rays, std::span<Hit> hits) {
  check_batch_sizes(rays.size(), hits.size());
  for_each_ray_parallel(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) hits[i] = structure.template intersect<Test>(rays[i]);
  });
}

template <class Test, class Structure>
void occluded_batch(const Structure& structure, unsigned threads, std::span<const Ray> rays,
                    std::span<std::uint8_t> occluded) {
  check_batch_sizes(rays.size(), occluded.size());
  for_each_ray_parallel(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) occluded[i] = structure.template occluded<Test>(rays[i]) ? 1 : 0;
  });
}

template <class Test, class Structure>
void intersect_counting_batch(const Structure& structure, unsigned threads, std::span<const Ray> rays,
                              std::span<Hit> hits, std::span<RayCost> costs) {
  check_batch_sizes(rays.size(), hits.size());
  check_batch_sizes(rays.size(), costs.size());
  for_each_ray_parallel(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      bvh::TraversalCounters counters;
      hits[i] = structure.template intersect<Test>(rays[i], counters);
      costs[i] = {static_cast<std::uint32_t>(counters.nodes_visited),
                  static_cast<std::uint32_t>(counters.triangles_tested)};
    }
  });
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
