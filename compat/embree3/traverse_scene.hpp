// One ray through a committed scene: the core scene's query (its top level,
// bvh8 per mesh, instances, user geometries), with this layer's part of
// Embree's protocol around it: masks and ids as Embree names them, filter
// functions through the core's SceneFilter, user geometry callbacks through
// the core's UserGeometry, and the hit written as an RTCHit.
//
// The hit follows Embree's definitions (doc/src/api/RTCHit.md and the
// triangle intersectors in kernels/geometry): u and v weight v1 and v2, so the
// hit point is (1-u-v) v0 + u v1 + v v2; Ng = cross(v1 - v0, v2 - v0), not
// normalized, in the space of the instanced geometry; a quad is the triangle
// pair (v0, v1, v3), (v2, v3, v1) with the quad's u, v on both.
#pragma once

#include <embree3/rtcore.h>

#include <cstring>

#include "rtaccel/triangle.hpp"
#include "scene.hpp"

namespace rtaccel::embree3 {

// What the query needs beyond the geometric ray, and what it found.
struct RayQuery {
  RayQuery(RTCIntersectContext* context_, bool context_filter_, const RTCRay& ray)
      : context(context_), context_filter(context_filter_), mask(ray.mask), time(ray.time), id(ray.id),
        flags(ray.flags) {}

  RTCIntersectContext* context;  // never null; instID[0] is the instance a callback runs in
  bool context_filter;           // the top scene's RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION
  unsigned mask;
  float time;
  unsigned id, flags;
  const SceneAccel* scene = nullptr;  // the top scene
  bool closest = true;
  // The user geometry whose callback runs (rtcFilterIntersection finds its filters here).
  const CoreGeometryInfo* user_geometry = nullptr;
  // The last candidate a filter or a user callback accepted, keyed by
  // (prim, geom, inst) of the core hit, with the RTCHit it left.
  bool stashed = false;
  Hit stash_key;
  RTCHit stash_hit{};

  void stash(const Hit& key, const RTCHit& hit) {
    stashed = true;
    stash_key = key;
    stash_hit = hit;
  }
  bool has_stash_for(const Hit& hit) const {
    return stashed && stash_key.prim == hit.prim && stash_key.geom == hit.geom && stash_key.inst == hit.inst;
  }
};

// The instance stack a hit reports: the core instance it came through, or
// else whatever the context holds (an application's own instancing pushes
// its id there before tracing from a user geometry callback).
inline unsigned embree_instance_id(std::uint32_t core_inst, const RTCIntersectContext* context) {
  return core_inst == kInvalidId ? context->instID[0] : core_inst;
}

// Sets context->instID[0] while a callback runs inside a core instance.
class InstanceScope {
 public:
  InstanceScope(RTCIntersectContext* context, std::uint32_t core_inst)
      : context_(context), saved_(context->instID[0]) {
    context_->instID[0] = embree_instance_id(core_inst, context);
  }
  ~InstanceScope() { context_->instID[0] = saved_; }
  InstanceScope(const InstanceScope&) = delete;
  InstanceScope& operator=(const InstanceScope&) = delete;

 private:
  RTCIntersectContext* context_;
  unsigned saved_;
};

inline std::uint32_t read_index(const BufferView& view, std::size_t prim, int corner) {
  std::uint32_t index;
  std::memcpy(&index, view.element(prim) + 4 * corner, sizeof index);
  return index;
}

// Embree's quad split: (v0, v1, v3) and (v2, v3, v1).
inline constexpr int kQuadCorners[2][3] = {{0, 1, 3}, {2, 3, 1}};

// The RTCHit of a core hit on geometry `info`: Embree's primitive id, its u
// and v, and Ng from the geometry's vertices.
inline RTCHit make_hit(const CoreGeometryInfo& info, const Hit& core_hit, const RTCIntersectContext* context) {
  RTCHit hit{};
  const bool quad = info.type == RTC_GEOMETRY_TYPE_QUAD;
  const bool second_half = quad && core_hit.prim % 2 == 1;
  hit.u = second_half ? 1.0f - core_hit.u : core_hit.u;
  hit.v = second_half ? 1.0f - core_hit.v : core_hit.v;
  hit.primID = quad ? core_hit.prim / 2 : core_hit.prim;
  hit.geomID = info.embree_id;
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l) hit.instID[l] = RTC_INVALID_GEOMETRY_ID;
  hit.instID[0] = embree_instance_id(core_hit.inst, context);
  if (info.type == RTC_GEOMETRY_TYPE_TRIANGLE || quad) {
    Vec3f v[3];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t index = read_index(info.index, hit.primID, quad ? kQuadCorners[second_half][c] : c);
      float xyz[3];
      std::memcpy(xyz, info.vertex.element(index), sizeof xyz);
      v[c] = {xyz[0], xyz[1], xyz[2]};
    }
    // cross(v2 - v0, v0 - v1) = cross(v1 - v0, v2 - v0), in the operand order
    // of Embree's intersectors, so that even the signs of zero components agree.
    const Vec3f ng = cross(v[2] - v[0], v[0] - v[1]);
    hit.Ng_x = ng.x;
    hit.Ng_y = ng.y;
    hit.Ng_z = ng.z;
  }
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
  if (q.context_filter && q.context->filter) {
    q.context->filter(&args);
    if (valid == 0) return false;
  }
  hit = candidate.hit;
  return true;
}

// The core's SceneFilter callback: a triangle candidate through the
// geometry's filter and the context's.
inline bool accept_candidate(const void* context, const Ray& ray, const Hit& candidate) {
  RayQuery& q = *static_cast<RayQuery*>(const_cast<void*>(context));
  const HitGeometry found = q.scene->geometry_of(candidate);
  if (!found.info) return true;
  if ((found.mask & q.mask) == 0) return false;  // a merged part the ray's mask excludes
  const CoreGeometryInfo* info = found.info;
  const RTCFilterFunctionN filter = q.closest ? info->intersect_filter : info->occluded_filter;
  if (!filter && !(q.context_filter && q.context->filter)) return true;
  Hit local = candidate;
  local.prim = found.prim;
  RTCHit hit = make_hit(*info, local, q.context);
  const InstanceScope inside(q.context, candidate.inst);
  if (!run_filters(filter, info->user_data, q, ray, candidate.t, hit)) return false;
  q.stash(candidate, hit);
  return true;
}

// The query a user geometry's core callbacks belong to (user_geometry.cpp):
// set for the duration of each ray query on the calling thread.
RayQuery*& current_query();

// Only scenes with user geometry pay for the thread-local (a call into the
// TLS resolver from a shared library).
class CurrentQuery {
 public:
  CurrentQuery(RayQuery& query, bool needed) : needed_(needed) {
    if (!needed_) return;
    saved_ = current_query();
    current_query() = &query;
  }
  ~CurrentQuery() {
    if (needed_) current_query() = saved_;
  }
  CurrentQuery(const CurrentQuery&) = delete;
  CurrentQuery& operator=(const CurrentQuery&) = delete;

 private:
  bool needed_;
  RayQuery* saved_ = nullptr;  // a callback may trace rays itself
};

// Closest (or any) accepted hit of `ray` in the scene; the core hit, or a miss.
template <bool kClosest>
Hit trace_scene(const SceneAccel& accel, const Ray& ray, RayQuery& q) {
  q.scene = &accel;
  q.closest = kClosest;
  const CurrentQuery current(q, accel.has_user_geometry);
  const rtaccel::Scene& core = *accel.core;
  const bool context_filter = q.context_filter && q.context->filter;
  const bool filtering = (kClosest ? accel.filters_closest : accel.filters_any) || context_filter;
  if constexpr (kClosest) {
    if (!filtering) return core.intersect(ray, q.mask);
    return core.intersect(ray, q.mask, SceneFilter{{&accept_candidate, &q}, context_filter});
  } else {
    const bool blocked = filtering ? core.occluded(ray, q.mask, SceneFilter{{&accept_candidate, &q}, context_filter})
                                   : core.occluded(ray, q.mask);
    Hit hit;
    if (blocked) hit.prim = 0;  // any primitive: only "occluded" is reported
    return hit;
  }
}

}  // namespace rtaccel::embree3
