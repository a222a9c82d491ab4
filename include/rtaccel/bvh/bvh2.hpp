// A built binary BVH over a triangle mesh, with inline single-ray queries for
// embedding. Build one with ObjectMedianBuilder or BinnedSahBuilder.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/bvh/node.hpp"
#include "rtaccel/bvh/traverse.hpp"
#include "rtaccel/hit_filter.hpp"
#include "rtaccel/mesh.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel::bvh {

// What a builder keeps of the leaves' triangles. corners_and_ids: their
// corners copied in leaf order (Bvh2::triangles, which Bvh2's own queries
// read) and their ids. ids_only: the ids alone, for a tree that is collapsed
// into another layout reading the corners from the mesh (the wide BVHs):
// the copy would cost 36 bytes per triangle of build memory and a pass.
enum class LeafData { corners_and_ids, ids_only };

struct Bvh2 {
  std::vector<Bvh2Node> nodes;                // nodes[0] is the root; empty for an empty mesh
  std::vector<TriangleVertices> triangles;  // in leaf order
  std::vector<std::uint32_t> triangle_ids;     // leaf order -> triangle index in the mesh

  // Closest hit (Hit{} on a miss). NaN rays and rays with tmin > tmax miss.
  // A filter (rtaccel/hit_filter.hpp) sees each candidate first.
  template <class Test = WatertightTest, class Counters = NoTraversalCounters, class Filter = AcceptEveryHit>
  Hit intersect(const Ray& input, Counters&& counters = {}, const Filter& filter = {}) const {
    const TraceableRay traced(input);
    const Ray& ray = traced.ray;
    Hit hit;
    if (is_degenerate_ray(ray)) return hit;
    const typename Test::RayData test_ray(ray);
    traverse<Query::closest>(
        nodes, ray,
        [&](std::uint32_t first, std::uint32_t count, float& tmax) {
          bool found = false;
          TriangleHit candidate;
          for (std::uint32_t i = first; i < first + count; ++i) {
            if (Test::intersect(triangles[i], test_ray, ray.tmin, tmax, candidate) &&
                is_preferred_hit(candidate.t, triangle_ids[i], tmax, hit.prim) &&
                filter_accepts(filter, candidate.t, traced.t_scale, triangle_ids[i], candidate.u, candidate.v)) {
              tmax = candidate.t;
              hit = {candidate.t, triangle_ids[i], candidate.u, candidate.v};
              found = true;
            }
          }
          return found;
        },
        counters);
    hit.t = traced.to_caller_t(hit.t);
    return hit;
  }

  // Any hit within [tmin, tmax]; stops at the first one found.
  template <class Test = WatertightTest, class Counters = NoTraversalCounters, class Filter = AcceptEveryHit>
  bool occluded(const Ray& input, Counters&& counters = {}, const Filter& filter = {}) const {
    const TraceableRay traced(input);
    const Ray& ray = traced.ray;
    if (is_degenerate_ray(ray)) return false;
    const typename Test::RayData test_ray(ray);
    return traverse<Query::any>(
        nodes, ray,
        [&](std::uint32_t first, std::uint32_t count, float& tmax) {
          TriangleHit candidate;
          for (std::uint32_t i = first; i < first + count; ++i)
            if (Test::intersect(triangles[i], test_ray, ray.tmin, tmax, candidate) &&
                filter_accepts(filter, candidate.t, traced.t_scale, triangle_ids[i], candidate.u, candidate.v))
              return true;
          return false;
        },
        counters);
  }
};

// Shape of a built tree, for AccelStats.
struct Bvh2Shape {
  std::size_t nodes = 0, leaves = 0;
  unsigned max_depth = 0;
  std::size_t max_leaf_triangles = 0;
  double mean_leaf_triangles = 0;
  // Goldsmith-Salmon SAH cost: (traversal_cost * sum of inner node areas +
  // triangle_cost * sum of leaf area * leaf triangles) / root area.
  double sah_cost = 0;
};
Bvh2Shape measure_shape(const Bvh2& bvh, float traversal_cost, float triangle_cost);

}  // namespace rtaccel::bvh
