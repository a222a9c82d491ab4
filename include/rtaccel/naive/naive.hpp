// The reference structure: every ray tests every valid triangle. It is the
// answer the other structures are checked against.
#pragma once

#include <cstdint>
#include <vector>

#include "rtaccel/bvh/traverse.hpp"  // traversal counters
#include "rtaccel/hit_filter.hpp"
#include "rtaccel/mesh.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel::naive {

struct TriangleList {
  std::vector<TriangleVertices> triangles;  // the valid triangles, in mesh order
  std::vector<std::uint32_t> triangle_ids;     // position in this list -> triangle index in the mesh

  static TriangleList build(const TriangleMesh& mesh);

  template <class Test = WatertightTest, class Counters = bvh::NoTraversalCounters, class Filter = AcceptEveryHit>
  Hit intersect(const Ray& input, Counters&& counters = {}, const Filter& filter = {}) const {
    const TraceableRay traced(input);
    const Ray& ray = traced.ray;
    Hit hit;
    if (is_degenerate_ray(ray)) return hit;
    const typename Test::RayData test_ray(ray);
    counters.test_triangles(static_cast<std::uint32_t>(triangles.size()));
    float tmax = ray.tmax;
    TriangleHit candidate;
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      if (Test::intersect(triangles[i], test_ray, ray.tmin, tmax, candidate) &&
          is_preferred_hit(candidate.t, triangle_ids[i], tmax, hit.prim) &&
          filter_accepts(filter, candidate.t, traced.t_scale, triangle_ids[i], candidate.u, candidate.v)) {
        tmax = candidate.t;
        hit = {candidate.t, triangle_ids[i], candidate.u, candidate.v};
      }
    }
    hit.t = traced.to_caller_t(hit.t);
    return hit;
  }

  template <class Test = WatertightTest, class Counters = bvh::NoTraversalCounters, class Filter = AcceptEveryHit>
  bool occluded(const Ray& input, Counters&& counters = {}, const Filter& filter = {}) const {
    const TraceableRay traced(input);
    const Ray& ray = traced.ray;
    if (is_degenerate_ray(ray)) return false;
    const typename Test::RayData test_ray(ray);
    TriangleHit candidate;
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      counters.test_triangles(1);
      if (Test::intersect(triangles[i], test_ray, ray.tmin, ray.tmax, candidate) &&
          filter_accepts(filter, candidate.t, traced.t_scale, triangle_ids[i], candidate.u, candidate.v))
        return true;
    }
    return false;
  }
};

}  // namespace rtaccel::naive
