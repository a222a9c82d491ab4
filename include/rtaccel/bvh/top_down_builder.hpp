// The shared skeleton of the top-down builders: take a node's primitives, ask
// a split policy where to cut, recurse. Policies differ only in that choice.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "rtaccel/bvh/build_input.hpp"

namespace rtaccel::bvh {

// A split policy is called with a node's primitives and their bounds. It
// either reorders them so that [0, k) and [k, size) are the two children and
// returns k (0 < k < size), or returns nullopt to make the node a leaf.
template <class SplitPolicy>
Bvh2 build_top_down(const TriangleMesh& mesh, unsigned max_depth, SplitPolicy&& choose_split) {
  std::vector<BuildPrimitive> primitives = make_build_primitives(mesh);
  Bvh2 bvh;
  if (primitives.empty()) return bvh;
  bvh.nodes.reserve(2 * primitives.size() - 1);
  bvh.nodes.emplace_back();

  struct PendingNode {
    std::uint32_t node;
    std::size_t begin, end;
    unsigned depth;
  };
  // Last in, first out, with the left child pushed last: the left subtree is
  // finished before the right one starts, giving depth-first order.
  std::vector<PendingNode> pending{{0, 0, primitives.size(), 0}};
  while (!pending.empty()) {
    const PendingNode task = pending.back();
    pending.pop_back();
    std::span<BuildPrimitive> node_primitives(primitives.data() + task.begin, task.end - task.begin);
    Aabb bounds;
    for (const BuildPrimitive& primitive : node_primitives) bounds.extend(primitive.bounds);
    bvh.nodes[task.node].bounds_min = bounds.min;
    bvh.nodes[task.node].bounds_max = bounds.max;

    const std::optional<std::size_t> split =
        (task.depth < max_depth && node_primitives.size() > 1) ? choose_split(node_primitives, bounds)
                                                                : std::nullopt;
    if (!split) {
      bvh.nodes[task.node].first_index = static_cast<std::uint32_t>(task.begin);
      bvh.nodes[task.node].triangle_count = static_cast<std::uint32_t>(node_primitives.size());
      continue;
    }
    const auto first_child = static_cast<std::uint32_t>(bvh.nodes.size());
    bvh.nodes[task.node].first_index = first_child;
    bvh.nodes[task.node].triangle_count = 0;
    bvh.nodes.emplace_back();
    bvh.nodes.emplace_back();
    const std::size_t middle = task.begin + *split;
    pending.push_back({first_child + 1, middle, task.end, task.depth + 1});
    pending.push_back({first_child, task.begin, middle, task.depth + 1});
  }
  store_leaf_triangles(mesh, primitives, bvh);
  return bvh;
}

// Bounds of the primitives' centroids: the split axis and bins are chosen on
// these rather than on the full boxes, as in Wald 2007.
inline Aabb centroid_bounds(std::span<const BuildPrimitive> primitives) {
  Aabb bounds;
  for (const BuildPrimitive& primitive : primitives) bounds.extend(primitive.centroid);
  return bounds;
}

}  // namespace rtaccel::bvh
