// The shared skeleton of the top-down builders: take a node's primitives, ask
// a split policy where to cut, recurse. Policies differ only in that choice.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "rtaccel/bvh/build_input.hpp"

namespace rtaccel::bvh {

// Node boxes are stored a little larger than their triangles' bounds. The
// float triangle test may report a hit a rounding error outside the exact
// triangle, and so outside its exact box, where naive finds it but the slab
// test rightly misses the box. The pad is 2^-20 of the box's extent (the
// error of Moller-Trumbore on a triangle reaching FLT_MAX was of that order)
// plus FLT_MIN (coordinates near zero, where products underflow: a hit at
// t = -0 on a triangle whose box starts at y = 2^-149, for a ray along y = 0);
// both found by fuzz_build_trace. It is deliberately not relative to the
// coordinates: Embree's watertight test tessellates a sphere at 2e5 from the
// origin into triangles two ulps wide, and a pad of a few ulps there made
// neighbouring boxes overlap and tracing twelve times slower.
inline float pad_outward(float bound, float extent, float direction) {
  const float padded = bound + direction * (extent * 0x1p-20f + std::numeric_limits<float>::min());
  if (std::isfinite(padded)) return padded;
  return direction * std::numeric_limits<float>::max();  // a box reaching FLT_MAX stays finite
}
// The extent is the box's largest, on every axis: a flat box (an
// axis-aligned triangle) gets a pad on its flat axis too, since the triangle
// test's error there is relative to the triangle's size (a ray starting
// 1.5e-12 above a unit triangle's plane and leaving it got t = -0).
inline Aabb padded_node_bounds(const Aabb& bounds) {
  const Vec3f extents = bounds.max - bounds.min;
  const float extent = std::max({extents.x, extents.y, extents.z});
  Aabb padded;
  for (int axis = 0; axis < 3; ++axis) {
    padded.min[axis] = pad_outward(bounds.min[axis], extent, -1.0f);
    padded.max[axis] = pad_outward(bounds.max[axis], extent, +1.0f);
  }
  return padded;
}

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
    const Aabb stored_bounds = padded_node_bounds(bounds);
    bvh.nodes[task.node].bounds_min = stored_bounds.min;
    bvh.nodes[task.node].bounds_max = stored_bounds.max;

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
