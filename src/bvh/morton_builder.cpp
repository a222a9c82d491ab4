#include "rtaccel/bvh/morton_builder.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include "huge_pages.hpp"
#include "morton_order.hpp"
#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

// The first primitive of [begin, end) of the sorted codes whose code has
// the highest bit in which the range's first and last codes differ (every
// code in the range shares the bits above it); the middle where they are
// all equal.
std::size_t split_position(const std::uint64_t* codes, std::size_t begin, std::size_t end) {
  const std::uint64_t first = codes[begin], last = codes[end - 1];
  if (first == last) return begin + (end - begin) / 2;
  const std::uint64_t bit = std::uint64_t{1} << (63 - std::countl_zero(first ^ last));
  return std::size_t(std::partition_point(codes + begin, codes + end, [&](std::uint64_t c) { return (c & bit) == 0; }) -
                     codes);
}

// The tree's shape over the sorted primitives, in the layout of the
// top-down builders (a node's descendants are its child pair, then the left
// child's descendants, then the right child's); bounds left unset.
std::vector<Bvh2Node> build_topology(const std::uint64_t* codes, std::size_t count, std::size_t leaf_size,
                                     unsigned max_depth) {
  struct Pending {
    std::size_t node, begin, end;
    unsigned depth;
  };
  std::vector<Bvh2Node> nodes;
  reserve_on_huge_pages(nodes, count / std::max<std::size_t>(1, leaf_size / 2) * 2 + 1);
  nodes.emplace_back();
  std::vector<Pending> pending{{0, 0, count, 0}};
  while (!pending.empty()) {
    const Pending task = pending.back();
    pending.pop_back();
    if (task.end - task.begin <= leaf_size || task.depth >= max_depth) {
      nodes[task.node].first_index = static_cast<std::uint32_t>(task.begin);
      nodes[task.node].triangle_count = static_cast<std::uint32_t>(task.end - task.begin);
      continue;
    }
    const std::size_t middle = split_position(codes, task.begin, task.end);
    const std::size_t first_child = nodes.size();
    nodes[task.node].first_index = static_cast<std::uint32_t>(first_child);
    nodes[task.node].triangle_count = 0;
    nodes.emplace_back();
    nodes.emplace_back();
    // The left child last, so that its subtree is finished first.
    pending.push_back({first_child + 1, middle, task.end, task.depth + 1});
    pending.push_back({first_child, task.begin, middle, task.depth + 1});
  }
  return nodes;
}

// Every node's box, bottom up: a leaf's the union of its primitives', an
// inner node's the union of its children's (the same floats as a top-down
// pass over each node's primitives, since a union is exact), stored padded
// as the top-down builders store them.
void set_bounds(std::vector<Bvh2Node>& nodes, std::span<const BuildPrimitive> primitives, bool parallel) {
  std::vector<Aabb> exact;
  resize_on_huge_pages(exact, nodes.size());
  const auto leaves = [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!nodes[i].is_leaf()) continue;
      Aabb box;
      for (std::uint32_t p = nodes[i].first_index; p < nodes[i].first_index + nodes[i].triangle_count; ++p)
        box.extend(primitives[p].bounds);
      exact[i] = box;
    }
  };
  if (parallel) {
    for_each_chunk(nodes.size(), kParallelChunk, leaves);
  } else {
    leaves(0, 0, nodes.size());
  }
  for (std::size_t i = nodes.size(); i-- > 0;) {  // children come after their parent
    if (!nodes[i].is_leaf()) {
      exact[i] = exact[nodes[i].first_index];
      exact[i].extend(exact[nodes[i].first_index + 1]);
    }
    const Aabb stored = padded_node_bounds(exact[i]);
    nodes[i].bounds_min = stored.min;
    nodes[i].bounds_max = stored.max;
  }
}

}  // namespace

Bvh2 MortonBuilder::build(const TriangleMesh& mesh, LeafData leaf_data) const {
  // Below this many triangles every pass is too short to share: measured on
  // armadillo, bunny00 and refined_elephant (52k-89k), two threads built in
  // 1.0-1.4x one thread's time; uniform 1M built 1.18x faster on two.
  constexpr std::size_t kSerialBelow = std::size_t{1} << 17;
  const unsigned threads = mesh.triangle_count() < kSerialBelow ? 1 : options_.threads;
  const bool parallel = threads != 1;
  MortonOrder order = sort_along_morton_curve(mesh, threads);
  const std::vector<BuildPrimitive>& primitives = order.primitives;
  const std::vector<std::uint64_t>& codes = order.codes;
  // The shape from the codes alone, then the boxes bottom up: one pass over
  // the primitives, where a top-down split would scan each level again.
  Bvh2 bvh;
  if (primitives.empty()) return bvh;
  run_build_arena(threads, [&] {
    bvh.nodes = build_topology(codes.data(), codes.size(), leaf_size_, options_.max_depth);
    set_bounds(bvh.nodes, primitives, parallel);
    store_leaf_order(mesh, primitives, parallel, bvh, leaf_data);
  });
  return bvh;
}

}  // namespace rtaccel::bvh
