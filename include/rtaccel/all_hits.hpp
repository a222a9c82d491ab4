// Every crossing of a ray with a mesh's surface, each counted once: the
// multi-hit query that ray parity (inside/outside tests, occupancy, signed
// distance) and trimesh-style "all intersections" need.
//
// The test is WatertightTest's (Woop, Benthin and Wald 2013), operation for
// operation, so no crossing is missed and each hit's t, u and v are those of
// the closest-hit queries; where a ray meets an edge or a corner shared by
// several triangles, the exactly zero edge functions are decided by a fill
// rule, as rasterizers decide pixels on shared edges (WatertightTest::
// intersect<true>): the two triangles of a shared edge see the same edge
// function with opposite signs, bit for bit, so one takes the crossing and
// the other does not; around a shared corner exactly one triangle of the
// fan does. A ray that grazes a silhouette edge meets two triangles of
// opposite facing on the same side of it: both or neither count, which
// keeps the parity of a closed mesh right.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/geometry.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel {

struct SurfaceHit {
  float t = 0.0f;
  std::uint32_t prim = kInvalidPrim;
  float u = 0.0f, v = 0.0f;  // weights of the triangle's second and third corner
};

class AllHitsQuery {
 public:
  // Over the mesh's valid triangles; the mesh may be destroyed after.
  explicit AllHitsQuery(const TriangleMesh& mesh, unsigned threads = 0);

  // The crossings within [tmin, tmax], by t (then triangle index), appended
  // to `out`. A NaN or degenerate ray has none.
  void hits(const Ray& ray, std::vector<SurfaceHit>& out) const;
  std::uint32_t count(const Ray& ray) const;

  // Batches over the threads: counts[i] of rays[i] (sizes must match); and
  // every ray's crossings, ray i's in hits[first[i] .. first[i + 1]).
  void count(std::span<const Ray> rays, std::span<std::uint32_t> counts) const;
  void hits(std::span<const Ray> rays, std::vector<std::size_t>& first, std::vector<SurfaceHit>& hits) const;

 private:
  template <class Visit>
  void walk(const Ray& ray, Visit&& visit) const;

  bvh::Bvh2 bvh_;
  unsigned threads_;
};

}  // namespace rtaccel
