#include "rtaccel/bvh/sweep_sah_builder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

#include <tbb/parallel_sort.h>

#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

// Nodes with more primitives sweep their three axes, and then partition the
// two other axes' lists, as concurrent tasks.
constexpr std::size_t kAxisTaskThreshold = std::size_t{1} << 14;

struct SweepCandidate {
  int axis = -1;
  std::size_t left_count = 0;  // the first left_count primitives in the axis's order go left
  float cost = std::numeric_limits<float>::infinity();
  Aabb left_bounds;
};

// The cheaper candidate wins; at equal cost the more balanced one. Equal
// costs are not rare: copies of one triangle give every position the same
// cost, and taking the first would peel one copy per level. A NaN cost (a
// box of infinite extent on one axis and none on another) never wins.
bool is_better(float cost, std::size_t left_count, const SweepCandidate& best, std::size_t count) {
  if (std::isnan(cost)) return false;
  if (best.axis < 0 || cost != best.cost) return best.axis < 0 || cost < best.cost;
  const auto imbalance = [count](std::size_t left) { return left * 2 > count ? left * 2 - count : count - left * 2; };
  return imbalance(left_count) < imbalance(best.left_count);
}

// The split policy over the sweep's own primitive order: three lists of
// primitive indices, each sorted by centroid along one axis (ties by index).
// A node is the same range [begin, end) of all three, holding the same
// primitives; splitting it partitions the lists stably, so each stays sorted.
// Concurrent nodes touch disjoint ranges and disjoint primitives only.
class SweepPolicy {
 public:
  SweepPolicy(const BuildOptions& options, std::span<const BuildPrimitive> primitives,
              const std::array<std::span<std::uint32_t>, 3>& order, const std::array<std::span<std::uint32_t>, 3>& scratch,
              const std::array<std::span<float>, 3>& right_cost, std::span<std::uint8_t> goes_left)
      : traversal_cost_(options.sah_traversal_cost),
        triangle_cost_(options.sah_triangle_cost),
        max_leaf_size_(options.sah_max_leaf_size),
        primitives_(primitives),
        order_(order),
        scratch_(scratch),
        right_cost_(right_cost),
        goes_left_(goes_left) {}

  std::optional<NodeSplit> operator()(std::size_t begin, std::size_t end, const NodeBounds& node,
                                      bool parallel) const {
    const std::size_t count = end - begin;
    const bool must_split = count > max_leaf_size_;
    const bool fork = parallel && count > kAxisTaskThreshold;
    bool coincident = true;
    for (int axis = 0; axis < 3; ++axis)
      coincident = coincident && centroid(axis, order_[axis][begin]) == centroid(axis, order_[axis][end - 1]);
    if (coincident) {
      // Centroids coincide: the same leaf rule as BinnedSahBuilder, halving
      // by (index) order so that the leaf-size bound holds in O(n log n).
      if (!must_split) return std::nullopt;
      return split(0, begin, end, count / 2, std::nullopt, fork);
    }

    std::array<SweepCandidate, 3> candidates;
    const float inverse_node_area = 1.0f / node.bounds.half_area();
    const auto sweep_axis = [&](int axis) { sweep(axis, begin, end, inverse_node_area, candidates[axis]); };
    if (fork) {
      fork_join([&] { sweep_axis(0); }, [&] { fork_join([&] { sweep_axis(1); }, [&] { sweep_axis(2); }); });
    } else {
      for (int axis = 0; axis < 3; ++axis) sweep_axis(axis);
    }
    SweepCandidate best;
    for (const SweepCandidate& candidate : candidates)
      if (candidate.axis >= 0 && is_better(candidate.cost, candidate.left_count, best, count)) best = candidate;

    if (best.axis < 0) {
      // No position has a cost at all (NaN areas): halve as above.
      if (!must_split) return std::nullopt;
      return split(0, begin, end, count / 2, std::nullopt, fork);
    }
    const float leaf_cost = triangle_cost_ * float(count);
    if (!must_split && !(best.cost < leaf_cost)) return std::nullopt;
    return split(best.axis, begin, end, best.left_count, best.left_bounds, fork);
  }

 private:
  float centroid(int axis, std::uint32_t primitive) const { return primitives_[primitive].centroid()[axis]; }

  // Evaluates the SAH at every position of one axis's list: a sweep from the
  // right stores area * count of everything right of each position, then a
  // sweep from the left evaluates them in order (MacDonald and Booth 1990).
  void sweep(int axis, std::size_t begin, std::size_t end, float inverse_node_area, SweepCandidate& best) const {
    const std::span<const std::uint32_t> order = order_[axis];
    const std::span<float> right_cost = right_cost_[axis];
    const std::size_t count = end - begin;
    Aabb right_bounds;
    for (std::size_t i = end - 1; i > begin; --i) {
      right_bounds.extend(primitives_[order[i]].bounds);
      right_cost[i] = right_bounds.half_area() * float(end - i);
    }
    Aabb left_bounds;
    for (std::size_t i = begin + 1; i < end; ++i) {
      left_bounds.extend(primitives_[order[i - 1]].bounds);
      const std::size_t left_count = i - begin;
      const float cost = traversal_cost_ + triangle_cost_ * inverse_node_area *
                                               (left_bounds.half_area() * float(left_count) + right_cost[i]);
      if (is_better(cost, left_count, best, count)) best = {axis, left_count, cost, left_bounds};
    }
  }

  Aabb bounds_of_list(std::span<const std::uint32_t> list, bool parallel) const {
    const auto accumulate = [&](Aabb& bounds, std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) bounds.extend(primitives_[list[i]].bounds);
    };
    if (!parallel || list.size() <= kParallelPassThreshold) {
      Aabb bounds;
      accumulate(bounds, 0, list.size());
      return bounds;
    }
    return chunked_reduce(list.size(), kParallelChunk, Aabb{}, accumulate,
                          [](Aabb& into, const Aabb& part) { into.extend(part); });
  }

  // Moves the primitives marked in goes_left_ to the front of one list's
  // range, keeping both sides in their sorted order.
  void partition_stably(int axis, std::size_t begin, std::size_t end) const {
    const std::span<std::uint32_t> order = order_[axis];
    const std::span<std::uint32_t> right = scratch_[axis];
    std::size_t left_end = begin, right_end = begin;
    for (std::size_t i = begin; i < end; ++i) {
      const std::uint32_t primitive = order[i];
      if (goes_left_[primitive]) {
        order[left_end++] = primitive;
      } else {
        right[right_end++] = primitive;
      }
    }
    std::copy(right.begin() + std::ptrdiff_t(begin), right.begin() + std::ptrdiff_t(right_end),
              order.begin() + std::ptrdiff_t(left_end));
  }

  // Splits [begin, end) after its first left_count primitives in `axis`'s order.
  NodeSplit split(int axis, std::size_t begin, std::size_t end, std::size_t left_count,
                  const std::optional<Aabb>& left_bounds, bool fork) const {
    const std::span<const std::uint32_t> order = order_[axis];
    const std::size_t middle = begin + left_count;
    for (std::size_t i = begin; i < end; ++i) goes_left_[order[i]] = i < middle ? 1 : 0;
    const int other[2] = {(axis + 1) % 3, (axis + 2) % 3};
    if (fork) {
      fork_join([&] { partition_stably(other[0], begin, end); }, [&] { partition_stably(other[1], begin, end); });
    } else {
      partition_stably(other[0], begin, end);
      partition_stably(other[1], begin, end);
    }
    NodeSplit result;
    result.middle = left_count;
    result.left.bounds = left_bounds ? *left_bounds : bounds_of_list(order.subspan(begin, left_count), fork);
    result.right.bounds = bounds_of_list(order.subspan(middle, end - middle), fork);
    return result;
  }

  float traversal_cost_, triangle_cost_;
  std::size_t max_leaf_size_;
  std::span<const BuildPrimitive> primitives_;
  std::array<std::span<std::uint32_t>, 3> order_, scratch_;
  std::array<std::span<float>, 3> right_cost_;
  std::span<std::uint8_t> goes_left_;
};

// Indices 0..n-1 sorted by centroid along `axis`, ties by index: a strict
// total order, so every sort (serial or parallel) gives the same list.
void sort_by_centroid(std::span<const BuildPrimitive> primitives, int axis, bool parallel,
                      std::span<std::uint32_t> order) {
  std::vector<std::pair<float, std::uint32_t>> keys(primitives.size());
  for (std::size_t i = 0; i < primitives.size(); ++i)
    keys[i] = {primitives[i].centroid()[axis], static_cast<std::uint32_t>(i)};
  const auto less = [](const std::pair<float, std::uint32_t>& a, const std::pair<float, std::uint32_t>& b) {
    return a.first < b.first || (a.first == b.first && a.second < b.second);
  };
  if (parallel) {
    tbb::parallel_sort(keys.begin(), keys.end(), less);
  } else {
    std::sort(keys.begin(), keys.end(), less);
  }
  for (std::size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].second;
}

}  // namespace

Bvh2 SweepSahBuilder::build(const TriangleMesh& mesh) const {
  const std::vector<BuildPrimitive> primitives = make_build_primitives(mesh);
  Bvh2 bvh;
  if (primitives.empty()) return bvh;
  const std::size_t count = primitives.size();
  const bool parallel = options_.threads != 1;
  std::array<std::vector<std::uint32_t>, 3> order, scratch;
  std::array<std::vector<float>, 3> right_cost;
  std::vector<std::uint8_t> goes_left(count);
  run_build_arena(options_.threads, [&] {
    for (int axis = 0; axis < 3; ++axis) {
      order[axis].resize(count);
      scratch[axis].resize(count);
      right_cost[axis].resize(count);
      sort_by_centroid(primitives, axis, parallel, order[axis]);
    }
    const SweepPolicy policy(options_, primitives, {order[0], order[1], order[2]},
                             {scratch[0], scratch[1], scratch[2]}, {right_cost[0], right_cost[1], right_cost[2]},
                             goes_left);
    TopDownBuild build(count, policy, options_.max_depth, parallel);
    bvh.nodes = build.build(bounds_of(primitives, parallel));
    // Leaves are ranges of any of the lists; the first one's order is the leaf order.
    std::vector<BuildPrimitive> leaf_order(count);
    for (std::size_t i = 0; i < count; ++i) leaf_order[i] = primitives[order[0][i]];
    store_leaf_order(mesh, leaf_order, parallel, bvh);
  });
  return bvh;
}

}  // namespace rtaccel::bvh
