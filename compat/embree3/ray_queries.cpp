// rtcIntersect1/4/8/16 and rtcOccluded1/4/8/16. Packets are answered lane
// by lane with the single-ray traversal; a lane takes part where its valid
// mask word is non-zero (Embree: -1 active, 0 inactive).
#include "errors.hpp"
#include "ray_query.hpp"

using namespace rtaccel::embree3;

namespace {

template <class Body>
void with_committed_scene(RTCScene handle, const void* rays, Body&& body) {
  Scene* scene = from_handle(handle);
  try {
    require(scene, "scene");
    require_pointer(rays, "ray");
    body(committed_accel(*scene));
  } catch (...) {
    report_current_exception(scene ? scene->device.get() : nullptr);
  }
}

template <unsigned N>
void intersect_packet(const int* valid, RTCScene scene, RTCIntersectContext* context, void* rayhit) {
  with_committed_scene(scene, rayhit, [&](const SceneAccel& accel) {
    require_pointer(valid, "valid mask");
    const QueryContext ctx(context);
    for (unsigned i = 0; i < N; ++i)
      if (valid[i] != 0) intersect_lane(accel, ctx.get(), rayhit, N, i);
  });
}

template <unsigned N>
void occluded_packet(const int* valid, RTCScene scene, RTCIntersectContext* context, void* ray) {
  with_committed_scene(scene, ray, [&](const SceneAccel& accel) {
    require_pointer(valid, "valid mask");
    const QueryContext ctx(context);
    for (unsigned i = 0; i < N; ++i)
      if (valid[i] != 0) occluded_lane(accel, ctx.get(), ray, N, i);
  });
}

}  // namespace

RTC_API void rtcIntersect1(RTCScene scene, struct RTCIntersectContext* context, struct RTCRayHit* rayhit) {
  with_committed_scene(scene, rayhit, [&](const SceneAccel& accel) {
    const QueryContext ctx(context);
    intersect_ray(accel, ctx.get(), *rayhit);
  });
}

RTC_API void rtcOccluded1(RTCScene scene, struct RTCIntersectContext* context, struct RTCRay* ray) {
  with_committed_scene(scene, ray, [&](const SceneAccel& accel) {
    const QueryContext ctx(context);
    occluded_ray(accel, ctx.get(), *ray);
  });
}

RTC_API void rtcIntersect4(const int* valid, RTCScene scene, struct RTCIntersectContext* context, struct RTCRayHit4* rayhit) {
  intersect_packet<4>(valid, scene, context, rayhit);
}
RTC_API void rtcIntersect8(const int* valid, RTCScene scene, struct RTCIntersectContext* context, struct RTCRayHit8* rayhit) {
  intersect_packet<8>(valid, scene, context, rayhit);
}
RTC_API void rtcIntersect16(const int* valid, RTCScene scene, struct RTCIntersectContext* context, struct RTCRayHit16* rayhit) {
  intersect_packet<16>(valid, scene, context, rayhit);
}
RTC_API void rtcOccluded4(const int* valid, RTCScene scene, struct RTCIntersectContext* context, struct RTCRay4* ray) {
  occluded_packet<4>(valid, scene, context, ray);
}
RTC_API void rtcOccluded8(const int* valid, RTCScene scene, struct RTCIntersectContext* context, struct RTCRay8* ray) {
  occluded_packet<8>(valid, scene, context, ray);
}
RTC_API void rtcOccluded16(const int* valid, RTCScene scene, struct RTCIntersectContext* context, struct RTCRay16* ray) {
  occluded_packet<16>(valid, scene, context, ray);
}
