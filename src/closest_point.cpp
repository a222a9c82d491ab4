// ClosestPointQuery: the tree, the order of large batches and the choice of
// walk (closest_point/closest_point_walk.hpp, for the baseline or AVX2).
#include "rtaccel/closest_point.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/parallel_sort.h>

#include "batch.hpp"
#include "bvh/huge_pages.hpp"
#include "closest_point/closest_point_includes.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"

namespace rtaccel {

ClosestPointQuery::ClosestPointQuery(const TriangleMesh& mesh, unsigned threads)
    : threads_(threads), avx2_(closest_point::avx2::compiled() && bvh::cpu_has_avx2()) {
  BuildOptions options;
  options.threads = threads;
  // Leaves larger than a ray tree's: a node costs a point query several
  // exact triangle tests' time (armadillo, 1M points in its box: traversal
  // cost 8 and leaves of up to 16 triangles answered 1.09x as fast as the
  // ray tree's 1 and 8).
  options.sah_traversal_cost = 8.0f;
  options.sah_max_leaf_size = 16;
  tree_ = bvh::collapse_to_wide<closest_point::kWidth>(bvh::BinnedSahBuilder(options, bvh::kPackWidth).build(mesh));
}

ClosestPoint ClosestPointQuery::closest(Vec3f query) const {
  return avx2_ ? closest_point::avx2::answer_one(tree_, query) : closest_point::portable::answer_one(tree_, query);
}

namespace {

// Ten bits of x spread to every third bit.
std::uint32_t spread_bits(std::uint32_t x) {
  x &= 1023u;
  x = (x | (x << 16)) & 0x030000FFu;
  x = (x | (x << 8)) & 0x0300F00Fu;
  x = (x | (x << 4)) & 0x030C30C3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

// A 30-bit Morton code of p in the box (clamped to it; 0 for a non-finite p).
std::uint32_t morton_code(Vec3f p, const Aabb& box) {
  std::uint32_t code = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const float extent = box.max[axis] - box.min[axis];
    const float unit = extent > 0 ? (p[axis] - box.min[axis]) / extent : 0.0f;
    const float cell = std::clamp(unit, 0.0f, 1.0f) * 1023.0f;  // NaN clamps to NaN: the test below
    code |= spread_bits(cell >= 0.0f ? std::uint32_t(cell) : 0u) << (2 - axis);
  }
  return code;
}

}  // namespace

void ClosestPointQuery::closest(std::span<const Vec3f> points, std::span<ClosestPoint> out) const {
  if (points.size() != out.size())
    throw std::invalid_argument("closest points: " + std::to_string(points.size()) + " points but " +
                                std::to_string(out.size()) + " results");
  // Large batches in the order of a Morton curve through the tree's box:
  // neighbouring queries walk the same nodes while they are in cache
  // (armadillo, 200k points uniform in its box: 1.2-1.4x the rate in the
  // caller's order). Each answer is its point's alone, so the order changes
  // nothing else.
  constexpr std::size_t kOrderedBatch = 4096;
  if (points.size() < kOrderedBatch || points.size() > 0xFFFFFFFFu || tree_.empty()) {
    detail::for_each_ray_parallel(threads_, points.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) out[i] = closest(points[i]);
    });
    return;
  }
  const Aabb box = tree_.bounds();
  std::vector<std::uint64_t> order;  // code << 32 | index
  bvh::resize_on_huge_pages(order, points.size());
  const bool parallel = threads_ != 1;
  detail::run_in_arena(threads_, [&] {
    const auto code_range = [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) order[i] = std::uint64_t(morton_code(points[i], box)) << 32 | i;
    };
    detail::for_each_range_in_arena(parallel, points.size(), detail::kRaysPerTask, code_range);
    // The keys are distinct (the index is in them): any sort gives one order.
    if (parallel) tbb::parallel_sort(order.begin(), order.end());
    else std::sort(order.begin(), order.end());
    const auto answer_range = [&](std::size_t begin, std::size_t end) {
      if (avx2_) closest_point::avx2::answer_in_order(tree_, points, order, begin, end, out);
      else closest_point::portable::answer_in_order(tree_, points, order, begin, end, out);
    };
    detail::for_each_range_in_arena(parallel, points.size(), detail::kRaysPerTask, answer_range);
  });
}

}  // namespace rtaccel
