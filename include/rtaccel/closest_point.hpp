// Closest-point queries: for a point in space, the nearest point of a mesh's
// surface, which triangle it lies on and where (barycentric weights), found
// by a nearest-first walk of an 8-wide BVH (bvh8's tree: eight child boxes'
// distances at once) that skips every box farther than the best triangle so
// far. Distances to triangles are computed in double precision.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/geometry.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel {

struct ClosestPoint {
  Vec3f point{};                     // on the surface
  float distance = 0.0f;             // from the query point
  std::uint32_t prim = kInvalidPrim;  // the triangle; kInvalidPrim with no valid triangle or a non-finite query
  float u = 0.0f, v = 0.0f;          // weights of the triangle's second and third corner at `point`
};

class ClosestPointQuery {
 public:
  // Over the mesh's valid triangles (TriangleMesh::validate); the mesh may
  // be destroyed after. threads: for building and for batches (0: all).
  explicit ClosestPointQuery(const TriangleMesh& mesh, unsigned threads = 0);

  // The nearest surface point; among triangles at the same distance, the
  // lowest index. A NaN or infinite query point, or a mesh without valid
  // triangles, gives prim = kInvalidPrim, distance +inf and point NaN.
  ClosestPoint closest(Vec3f point) const;
  // closest() of each point, spread over the threads (a large batch is
  // taken in the order of a Morton curve through the mesh, for the cache);
  // out.size() must equal points.size().
  void closest(std::span<const Vec3f> points, std::span<ClosestPoint> out) const;

  std::size_t triangle_count() const { return tree_.triangle_references; }

 private:
  bvh::WideBvh<8> tree_;
  unsigned threads_;
  bool avx2_;  // the walk compiled for AVX2 (the same answers, faster)
};

}  // namespace rtaccel
