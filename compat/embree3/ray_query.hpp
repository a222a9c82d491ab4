// One RTCRayHit / RTCRay answered in place: the shared step of every ray
// query entry point (single rays, packets, streams).
#pragma once

#include <embree3/rtcore.h>

#include <limits>

#include "traverse_scene.hpp"

namespace rtaccel::embree3 {

// The context a query runs with: the caller's, or a default one for NULL.
class QueryContext {
 public:
  explicit QueryContext(RTCIntersectContext* context) : context_(context) {
    if (context_ == nullptr) {
      rtcInitIntersectContext(&fallback_);
      context_ = &fallback_;
    }
  }
  RTCIntersectContext* get() const { return context_; }

 private:
  RTCIntersectContext* context_;
  RTCIntersectContext fallback_;
};

inline Ray geometric_ray(const RTCRay& r) {
  Ray ray;
  ray.org = {r.org_x, r.org_y, r.org_z};
  ray.tmin = r.tnear;
  ray.dir = {r.dir_x, r.dir_y, r.dir_z};
  ray.tmax = r.tfar;
  return ray;
}

// Closest hit: on a hit, tfar and the hit are written; on a miss (and for an
// inactive ray: NaN, or tnear > tfar) nothing is.
inline bool intersect_ray(const SceneAccel& accel, RTCIntersectContext* context, RTCRayHit& rayhit) {
  const Ray ray = geometric_ray(rayhit.ray);
  if (is_degenerate_ray(ray)) return false;
  RayQuery q(context, accel.context_filter, rayhit.ray);
  const Hit hit = trace_scene<true>(accel, ray, q);
  if (!hit.is_hit()) return false;
  const HitGeometry found = accel.geometry_of(hit);
  if (!found.info) return false;
  Hit local = hit;
  local.prim = found.prim;
  rayhit.ray.tfar = hit.t;
  rayhit.hit = q.has_stash_for(hit) ? q.stash_hit : make_hit(*found.info, local, context);
  return true;
}

// Any hit: an occluded ray gets tfar = -inf; anything else is left alone.
inline bool occluded_ray(const SceneAccel& accel, RTCIntersectContext* context, RTCRay& r) {
  const Ray ray = geometric_ray(r);
  if (is_degenerate_ray(ray)) return false;
  RayQuery q(context, accel.context_filter, r);
  if (!trace_scene<false>(accel, ray, q).is_hit()) return false;
  r.tfar = -std::numeric_limits<float>::infinity();
  return true;
}

// Lane i of a structure-of-arrays packet of width N (RTCRayN, RTCHitN):
// field f of lane i is the 4-byte word f * N + i.
inline RTCRay load_ray_lane(const void* packet, unsigned n, unsigned i) {
  const float* f = static_cast<const float*>(packet);
  const unsigned* u = static_cast<const unsigned*>(packet);
  return RTCRay{f[0 * n + i], f[1 * n + i], f[2 * n + i], f[3 * n + i], f[4 * n + i], f[5 * n + i],
                f[6 * n + i], f[7 * n + i], f[8 * n + i], u[9 * n + i], u[10 * n + i], u[11 * n + i]};
}

inline void store_tfar_lane(void* packet, unsigned n, unsigned i, float tfar) { static_cast<float*>(packet)[8 * n + i] = tfar; }

inline RTCHit load_hit_lane(const void* packet, unsigned n, unsigned i) {
  const float* f = static_cast<const float*>(packet);
  const unsigned* u = static_cast<const unsigned*>(packet);
  RTCHit hit{f[0 * n + i], f[1 * n + i], f[2 * n + i], f[3 * n + i], f[4 * n + i], u[5 * n + i], u[6 * n + i], {}};
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l) hit.instID[l] = u[(7 + l) * n + i];
  return hit;
}

inline void store_hit_lane(void* packet, unsigned n, unsigned i, const RTCHit& hit) {
  float* f = static_cast<float*>(packet);
  unsigned* u = static_cast<unsigned*>(packet);
  f[0 * n + i] = hit.Ng_x;
  f[1 * n + i] = hit.Ng_y;
  f[2 * n + i] = hit.Ng_z;
  f[3 * n + i] = hit.u;
  f[4 * n + i] = hit.v;
  u[5 * n + i] = hit.primID;
  u[6 * n + i] = hit.geomID;
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l) u[(7 + l) * n + i] = hit.instID[l];
}

// A packet of width n: RTCRayN followed by RTCHitN (the hit starts at word 12 n).
inline void intersect_lane(const SceneAccel& accel, RTCIntersectContext* context, void* packet, unsigned n, unsigned i) {
  RTCRayHit rayhit;
  rayhit.ray = load_ray_lane(packet, n, i);
  void* hits = static_cast<float*>(packet) + 12 * n;
  rayhit.hit = load_hit_lane(hits, n, i);
  if (!intersect_ray(accel, context, rayhit)) return;  // no hit: leave the lane as it was
  store_tfar_lane(packet, n, i, rayhit.ray.tfar);
  store_hit_lane(hits, n, i, rayhit.hit);
}

inline void occluded_lane(const SceneAccel& accel, RTCIntersectContext* context, void* packet, unsigned n, unsigned i) {
  RTCRay ray = load_ray_lane(packet, n, i);
  if (occluded_ray(accel, context, ray)) store_tfar_lane(packet, n, i, ray.tfar);
}

}  // namespace rtaccel::embree3
