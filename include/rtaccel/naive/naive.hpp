// The reference structure: every ray tests every valid triangle. It is the
// answer the other structures are checked against.
#pragma once

#include <cstdint>
#include <vector>

#include "rtaccel/bvh/traverse.hpp"  // traversal counters
#include "rtaccel/mesh.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel::naive {

struct TriangleList {
  std::vector<PrecomputedTriangle> triangles;  // the valid triangles, in mesh order
  std::vector<std::uint32_t> triangle_ids;     // position in this list -> triangle index in the mesh

  static TriangleList build(const TriangleMesh& mesh);

  template <class Counters = bvh::NoTraversalCounters>
  Hit intersect(const Ray& ray, Counters&& counters = {}) const {
    Hit hit;
    if (is_degenerate_ray(ray)) return hit;
    counters.test_triangles(static_cast<std::uint32_t>(triangles.size()));
    float tmax = ray.tmax;
    TriangleHit candidate;
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      if (intersect_triangle(triangles[i], ray.org, ray.dir, ray.tmin, tmax, candidate)) {
        tmax = candidate.t;
        hit = {candidate.t, triangle_ids[i], candidate.u, candidate.v};
      }
    }
    return hit;
  }

  bool occluded(const Ray& ray) const {
    if (is_degenerate_ray(ray)) return false;
    TriangleHit candidate;
    for (const PrecomputedTriangle& triangle : triangles)
      if (intersect_triangle(triangle, ray.org, ray.dir, ray.tmin, ray.tmax, candidate)) return true;
    return false;
  }
};

}  // namespace rtaccel::naive
