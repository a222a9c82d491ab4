// One ray through a committed scene: the triangle level, then the instance
// level, whose leaves move the ray into the instance's space and recurse
// (DESIGN.md, "Plan for what comes later"). Both run the inline Bvh2
// traversal of rtaccel/bvh/traverse.hpp with leaf callbacks for masks,
// filter callbacks and instances.
//
// The hit follows Embree's definitions (doc/src/api/RTCHit.md and the
// triangle intersectors in kernels/geometry): u and v weight v1 and v2, so the
// hit point is (1-u-v) v0 + u v1 + v v2; Ng = cross(v1 - v0, v2 - v0), not
// normalized, in the space of the instanced geometry; a quad is the triangle
// pair (v0, v1, v3), (v2, v3, v1) with the quad's u, v on both.
#pragma once

#include <embree3/rtcore.h>

#include "rtaccel/bvh/traverse.hpp"
#include "rtaccel/triangle.hpp"
#include "scene.hpp"

namespace rtaccel::embree3 {

// What the query needs beyond the geometric ray, and what it found.
struct RayQuery {
  RTCIntersectContext* context;  // never null; instID[] is the instance stack
  bool context_filter;           // the top scene's RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION
  unsigned mask;
  float time;
  unsigned id, flags;
  unsigned level = 0;  // instances entered
  RTCHit hit{};
};

inline RTCHit make_hit(const TriangleVertices& tri, const TrianglePrim& prim, const TriangleHit& th, const RayQuery& q) {
  // cross(v2 - v0, v0 - v1) = cross(v1 - v0, v2 - v0), in the operand order
  // of Embree's intersectors, so that even the signs of zero components agree.
  const Vec3f ng = cross(tri.v2 - tri.v0, tri.v0 - tri.v1);
  RTCHit hit;
  hit.Ng_x = ng.x;
  hit.Ng_y = ng.y;
  hit.Ng_z = ng.z;
  hit.u = prim.quad_half == 2 ? 1.0f - th.u : th.u;
  hit.v = prim.quad_half == 2 ? 1.0f - th.v : th.v;
  hit.primID = prim.prim_id;
  hit.geomID = prim.geom_id;
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l)
    hit.instID[l] = l < q.level ? q.context->instID[l] : RTC_INVALID_GEOMETRY_ID;
  return hit;
}

// Embree's filter protocol for one ray (N = 1): the ray as the geometry sees
// it with tfar at the candidate's distance, followed in memory by the
// candidate hit (filters read it through RTCRayHitN); the geometry's filter
// first, then the context's. Returns false when either rejects the hit;
// on acceptance `hit` takes what the filters left in it.
inline bool run_filters(RTCFilterFunctionN geometry_filter, void* user_data, RayQuery& q, const Ray& ray, float t,
                        RTCHit& hit) {
  RTCRayHit candidate;
  candidate.ray = {ray.org.x, ray.org.y, ray.org.z, ray.tmin, ray.dir.x, ray.dir.y, ray.dir.z, q.time,
                   t,         q.mask,    q.id,      q.flags};
  candidate.hit = hit;
  int valid = -1;
  const RTCFilterFunctionNArguments args{&valid, user_data, q.context, reinterpret_cast<RTCRayN*>(&candidate.ray),
                                         reinterpret_cast<RTCHitN*>(&candidate.hit), 1};
  if (geometry_filter) {
    geometry_filter(&args);
    if (valid == 0) return false;
  }
  if (q.context->filter) {
    q.context->filter(&args);
    if (valid == 0) return false;
  }
  hit = candidate.hit;
  return true;
}

// Closest (or any) accepted hit of `ray` with t in [ray.tmin, tfar]; lowers
// tfar to it and leaves it in q.hit.
template <bvh::Query kQuery>
bool trace_scene(const SceneAccel& accel, const Ray& ray, float& tfar, RayQuery& q) {
  constexpr bool kClosest = kQuery == bvh::Query::closest;
  bool found = false;
  const TriangleLevel& level = *accel.triangles;
  if (!level.bvh.nodes.empty()) {
    Ray r = ray;
    r.tmax = tfar;
    const WatertightTest::RayData test_ray(r);
    found = bvh::traverse<kQuery>(level.bvh.nodes, r, [&](std::uint32_t first, std::uint32_t count, float& tmax) {
      bool leaf_hit = false;
      for (std::uint32_t i = first; i < first + count; ++i) {
        const TrianglePrim& prim = level.leaf_prims[i];
        const GeometryInfo& info = accel.geometries[prim.geom_id];
        if ((info.mask & q.mask) == 0) continue;
        TriangleHit th;
        if (!WatertightTest::intersect(level.bvh.triangles[i], test_ray, r.tmin, tmax, th)) continue;
        RTCHit hit = make_hit(level.bvh.triangles[i], prim, th, q);
        const RTCFilterFunctionN filter = kClosest ? info.intersect_filter : info.occluded_filter;
        if ((filter || (q.context_filter && q.context->filter)) && !run_filters(filter, info.user_data, q, r, th.t, hit))
          continue;
        tmax = tfar = th.t;
        q.hit = hit;
        leaf_hit = true;
        if constexpr (!kClosest) return true;
      }
      return leaf_hit;
    });
    if (found && !kClosest) return true;
  }
  if (accel.instance_nodes.empty() || q.level >= RTC_MAX_INSTANCE_LEVEL_COUNT) return found;
  Ray r = ray;
  r.tmax = tfar;
  found |= bvh::traverse<kQuery>(accel.instance_nodes, r, [&](std::uint32_t first, std::uint32_t count, float& tmax) {
    bool leaf_hit = false;
    for (std::uint32_t i = first; i < first + count; ++i) {
      const InstanceInfo& instance = accel.instances[i];
      if ((instance.mask & q.mask) == 0) continue;
      Ray local;
      local.org = instance.world_to_local.point(ray.org);
      local.dir = instance.world_to_local.vector(ray.dir);
      local.tmin = ray.tmin;
      local.tmax = tmax;
      if (is_degenerate_ray(local)) continue;
      q.context->instID[q.level++] = instance.geom_id;
      float t = tmax;
      const bool hit = trace_scene<kQuery>(*instance.child, local, t, q);
      q.context->instID[--q.level] = RTC_INVALID_GEOMETRY_ID;
      if (!hit) continue;
      tmax = tfar = t;
      leaf_hit = true;
      if constexpr (!kClosest) return true;
    }
    return leaf_hit;
  });
  return found;
}

}  // namespace rtaccel::embree3
