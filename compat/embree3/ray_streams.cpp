// The stream queries: rtcIntersect1M/1Mp/NM/Np and rtcOccluded1M/1Mp/NM/Np
// (doc/src/api/rtcIntersect1M.md and siblings), answered ray by ray.
// Streams have no valid mask: a ray with tnear > tfar is inactive.
#include "errors.hpp"
#include "ray_query.hpp"

using namespace rtaccel::embree3;

namespace {

template <class Body>
void with_committed_scene(RTCScene handle, const void* rays, unsigned count, Body&& body) {
  Scene* scene = from_handle(handle);
  try {
    require(scene, "scene");
    if (count == 0) return;
    require_pointer(rays, "rays");
    body(committed_accel(*scene));
  } catch (...) {
    report_current_exception(scene ? scene->device.get() : nullptr);
  }
}

template <class T>
T* at_stride(T* base, std::size_t index, std::size_t stride) {
  using Byte = std::conditional_t<std::is_const_v<T>, const std::byte, std::byte>;
  return reinterpret_cast<T*>(reinterpret_cast<Byte*>(base) + index * stride);
}

}  // namespace

RTC_API void rtcIntersect1M(RTCScene scene, struct RTCIntersectContext* context, struct RTCRayHit* rayhit, unsigned int m,
                            size_t stride) {
  with_committed_scene(scene, rayhit, m, [&](const SceneAccel& accel) {
    const QueryContext ctx(context);
    for (unsigned i = 0; i < m; ++i) intersect_ray(accel, ctx.get(), *at_stride(rayhit, i, stride));
  });
}

RTC_API void rtcIntersect1Mp(RTCScene scene, struct RTCIntersectContext* context, struct RTCRayHit** rayhit, unsigned int m) {
  with_committed_scene(scene, rayhit, m, [&](const SceneAccel& accel) {
    const QueryContext ctx(context);
    for (unsigned i = 0; i < m; ++i) intersect_ray(accel, ctx.get(), require(rayhit[i], "ray pointer"));
  });
}

RTC_API void rtcIntersectNM(RTCScene scene, struct RTCIntersectContext* context, struct RTCRayHitN* rayhit, unsigned int n,
                            unsigned int m, size_t stride) {
  with_committed_scene(scene, rayhit, m, [&](const SceneAccel& accel) {
    if (n == 0) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcIntersectNM: packet size 0");
    const QueryContext ctx(context);
    for (unsigned j = 0; j < m; ++j)
      for (unsigned i = 0; i < n; ++i) intersect_lane(accel, ctx.get(), at_stride(rayhit, j, stride), n, i);
  });
}

RTC_API void rtcIntersectNp(RTCScene scene, struct RTCIntersectContext* context, const struct RTCRayHitNp* rayhit, unsigned int n) {
  with_committed_scene(scene, rayhit, n, [&](const SceneAccel& accel) {
    const RTCRayNp& r = rayhit->ray;
    const RTCHitNp& h = rayhit->hit;
    const QueryContext ctx(context);
    for (unsigned i = 0; i < n; ++i) {
      RTCRayHit one;
      one.ray = {r.org_x[i], r.org_y[i], r.org_z[i], r.tnear[i], r.dir_x[i], r.dir_y[i],
                 r.dir_z[i], r.time[i],  r.tfar[i],  r.mask[i],  r.id[i],    r.flags[i]};
      one.hit = {};
      if (!intersect_ray(accel, ctx.get(), one)) continue;
      r.tfar[i] = one.ray.tfar;
      h.Ng_x[i] = one.hit.Ng_x;
      h.Ng_y[i] = one.hit.Ng_y;
      h.Ng_z[i] = one.hit.Ng_z;
      h.u[i] = one.hit.u;
      h.v[i] = one.hit.v;
      h.primID[i] = one.hit.primID;
      h.geomID[i] = one.hit.geomID;
      for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l) h.instID[l][i] = one.hit.instID[l];
    }
  });
}

RTC_API void rtcOccluded1M(RTCScene scene, struct RTCIntersectContext* context, struct RTCRay* ray, unsigned int m,
                           size_t stride) {
  with_committed_scene(scene, ray, m, [&](const SceneAccel& accel) {
    const QueryContext ctx(context);
    for (unsigned i = 0; i < m; ++i) occluded_ray(accel, ctx.get(), *at_stride(ray, i, stride));
  });
}

RTC_API void rtcOccluded1Mp(RTCScene scene, struct RTCIntersectContext* context, struct RTCRay** ray, unsigned int m) {
  with_committed_scene(scene, ray, m, [&](const SceneAccel& accel) {
    const QueryContext ctx(context);
    for (unsigned i = 0; i < m; ++i) occluded_ray(accel, ctx.get(), require(ray[i], "ray pointer"));
  });
}

RTC_API void rtcOccludedNM(RTCScene scene, struct RTCIntersectContext* context, struct RTCRayN* ray, unsigned int n,
                           unsigned int m, size_t stride) {
  with_committed_scene(scene, ray, m, [&](const SceneAccel& accel) {
    if (n == 0) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcOccludedNM: packet size 0");
    const QueryContext ctx(context);
    for (unsigned j = 0; j < m; ++j)
      for (unsigned i = 0; i < n; ++i) occluded_lane(accel, ctx.get(), at_stride(ray, j, stride), n, i);
  });
}

RTC_API void rtcOccludedNp(RTCScene scene, struct RTCIntersectContext* context, const struct RTCRayNp* ray, unsigned int n) {
  with_committed_scene(scene, ray, n, [&](const SceneAccel& accel) {
    const QueryContext ctx(context);
    for (unsigned i = 0; i < n; ++i) {
      RTCRay one{ray->org_x[i], ray->org_y[i], ray->org_z[i], ray->tnear[i], ray->dir_x[i], ray->dir_y[i],
                 ray->dir_z[i], ray->time[i],  ray->tfar[i],  ray->mask[i],  ray->id[i],    ray->flags[i]};
      if (occluded_ray(accel, ctx.get(), one)) ray->tfar[i] = one.tfar;
    }
  });
}
