// Stack-based BVH2 traversal, templated over the leaf intersector so that the
// same tree code serves triangles, instances or filtered leaves.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <utility>

#include "rtaccel/bvh/node.hpp"
#include "rtaccel/ray_box.hpp"

namespace rtaccel::bvh {

// No build produces a deeper tree (BuildOptions::max_depth <= 64), and the
// stack holds at most one pending sibling per level.
inline constexpr int kTraversalStackSize = 64;

// Counters for the counting variant of a traversal. The fast path uses
// NoTraversalCounters, whose empty inline members compile away.
struct NoTraversalCounters {
  void visit_node() {}
  void test_triangles(std::uint32_t) {}
};
struct TraversalCounters {
  std::uint64_t nodes_visited = 0;
  std::uint64_t triangles_tested = 0;
  void visit_node() { ++nodes_visited; }
  void test_triangles(std::uint32_t count) { triangles_tested += count; }
};

enum class Query { closest, any };

// Boxes are culled against the ray interval widened by this relative margin.
// The slab test is conservative for the exact ray (Ize 2013), but a
// triangle's computed t carries its own rounding error, so a box whose
// rounded entry lies an ulp or two beyond the closest hit so far may still
// hold a triangle whose computed t is smaller (found by fuzz_build_trace:
// without the margin bvh-sah returned a hit one ulp further than naive's).
// 2^-16 costs nothing measurable: few boxes start that close behind a hit.
inline constexpr float kCullMargin = 0x1p-16f;
inline float widen_upper(float t) { return t + std::fabs(t) * kCullMargin; }
inline float widen_lower(float t) { return t - std::fabs(t) * kCullMargin; }

// Walks the tree nearest child first. `intersect_leaf(first, count, tmax)`
// tests a leaf's primitives and returns true when it found a hit; on a hit it
// must lower `tmax` to the hit distance (closest query), which prunes every
// box entered beyond it, including the pending ones on the stack. For an any
// query, the first leaf that reports a hit ends the walk; it returns whether
// any leaf reported one.
template <Query kQuery, class LeafIntersector, class Counters = NoTraversalCounters>
inline bool traverse(std::span<const Bvh2Node> nodes, const Ray& ray, LeafIntersector&& intersect_leaf,
                     Counters&& counters = {}) {
  if (nodes.empty()) return false;
  const BoxTestRay box_ray(ray);
  float tmax = ray.tmax;  // the leaf intersector lowers it to the closest hit
  const float cull_tmin = widen_lower(ray.tmin);
  float cull_tmax = widen_upper(tmax);
  float entry = 0.0f;
  counters.visit_node();
  if (!intersect_box(nodes[0].bounds_data(), box_ray, cull_tmin, cull_tmax, entry)) return false;

  struct PendingNode {
    std::uint32_t index;
    float entry;
  };
  PendingNode stack[kTraversalStackSize];
  int stack_size = 0;
  bool found = false;
  std::uint32_t current = 0;

  for (;;) {
    const Bvh2Node& node = nodes[current];
    if (node.is_leaf()) {
      counters.test_triangles(node.triangle_count);
      if (intersect_leaf(node.first_index, node.triangle_count, tmax)) {
        found = true;
        if constexpr (kQuery == Query::any) return true;
        cull_tmax = widen_upper(tmax);
      }
    } else {
      const std::uint32_t left = node.first_index, right = node.first_index + 1;
      float left_entry = 0.0f, right_entry = 0.0f;
      counters.visit_node();
      counters.visit_node();
      const bool hit_left = intersect_box(nodes[left].bounds_data(), box_ray, cull_tmin, cull_tmax, left_entry);
      const bool hit_right = intersect_box(nodes[right].bounds_data(), box_ray, cull_tmin, cull_tmax, right_entry);
      if (hit_left && hit_right) {
        PendingNode near_child{left, left_entry}, far_child{right, right_entry};
        if (right_entry < left_entry) std::swap(near_child, far_child);
        stack[stack_size++] = far_child;
        current = near_child.index;
        continue;
      }
      if (hit_left) { current = left; continue; }
      if (hit_right) { current = right; continue; }
    }
    // Pop the next pending node that the shrunken interval still reaches.
    for (;;) {
      if (stack_size == 0) return found;
      const PendingNode pending = stack[--stack_size];
      if (pending.entry <= cull_tmax) {
        current = pending.index;
        break;
      }
    }
  }
}

}  // namespace rtaccel::bvh
