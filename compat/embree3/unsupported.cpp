// Every rtc* function of the header whose feature this library does not
// implement: user geometry, curves and points, subdivision surfaces and
// their half-edge topology, point queries, collision, and the BVH builder
// API. Each one reports RTC_ERROR_INVALID_OPERATION naming the feature (or
// INVALID_ARGUMENT for a NULL handle, as everywhere) and returns a neutral
// value: NULL, false or RTC_INVALID_GEOMETRY_ID.
#include "errors.hpp"
#include "geometry.hpp"
#include "scene.hpp"

using namespace rtaccel::embree3;

namespace {

void unsupported_on_geometry(RTCGeometry handle, const char* feature) {
  Geometry* geometry = from_handle(handle);
  try {
    require(geometry, "geometry");
    fail_unsupported(feature);
  } catch (...) {
    report_current_exception(geometry ? geometry->device.get() : nullptr);
  }
}

void unsupported_on_scene(RTCScene handle, const char* feature) {
  Scene* scene = from_handle(handle);
  try {
    require(scene, "scene");
    fail_unsupported(feature);
  } catch (...) {
    report_current_exception(scene ? scene->device.get() : nullptr);
  }
}

void unsupported_on_device(RTCDevice handle, const char* feature) {
  Device* device = from_handle(handle);
  try {
    require(device, "device");
    fail_unsupported(feature);
  } catch (...) {
    report_current_exception(device);
  }
}

// For functions whose arguments name no device: the error goes to the
// thread's device-less error code (rtcGetDeviceError(NULL)).
void unsupported_without_device(const char* feature) {
  try {
    fail_unsupported(feature);
  } catch (...) {
    report_current_exception(nullptr);
  }
}

}  // namespace

// Curves and points.
RTC_API void rtcSetGeometryMaxRadiusScale(RTCGeometry g, float) { unsupported_on_geometry(g, "curve and point geometry (rtcSetGeometryMaxRadiusScale)"); }

// Subdivision surfaces and their topology.
RTC_API void rtcSetGeometryTessellationRate(RTCGeometry g, float) { unsupported_on_geometry(g, "subdivision and curve tessellation (rtcSetGeometryTessellationRate)"); }
RTC_API void rtcSetGeometryTopologyCount(RTCGeometry g, unsigned int) { unsupported_on_geometry(g, "subdivision geometry (rtcSetGeometryTopologyCount)"); }
RTC_API void rtcSetGeometrySubdivisionMode(RTCGeometry g, unsigned int, enum RTCSubdivisionMode) { unsupported_on_geometry(g, "subdivision geometry (rtcSetGeometrySubdivisionMode)"); }
RTC_API void rtcSetGeometryVertexAttributeTopology(RTCGeometry g, unsigned int, unsigned int) { unsupported_on_geometry(g, "subdivision geometry (rtcSetGeometryVertexAttributeTopology)"); }
RTC_API void rtcSetGeometryDisplacementFunction(RTCGeometry g, RTCDisplacementFunctionN) { unsupported_on_geometry(g, "subdivision geometry (rtcSetGeometryDisplacementFunction)"); }
RTC_API unsigned int rtcGetGeometryFirstHalfEdge(RTCGeometry g, unsigned int) {
  unsupported_on_geometry(g, "half-edge queries (rtcGetGeometryFirstHalfEdge)");
  return RTC_INVALID_GEOMETRY_ID;
}
RTC_API unsigned int rtcGetGeometryFace(RTCGeometry g, unsigned int) {
  unsupported_on_geometry(g, "half-edge queries (rtcGetGeometryFace)");
  return RTC_INVALID_GEOMETRY_ID;
}
RTC_API unsigned int rtcGetGeometryNextHalfEdge(RTCGeometry g, unsigned int) {
  unsupported_on_geometry(g, "half-edge queries (rtcGetGeometryNextHalfEdge)");
  return RTC_INVALID_GEOMETRY_ID;
}
RTC_API unsigned int rtcGetGeometryPreviousHalfEdge(RTCGeometry g, unsigned int) {
  unsupported_on_geometry(g, "half-edge queries (rtcGetGeometryPreviousHalfEdge)");
  return RTC_INVALID_GEOMETRY_ID;
}
RTC_API unsigned int rtcGetGeometryOppositeHalfEdge(RTCGeometry g, unsigned int, unsigned int) {
  unsupported_on_geometry(g, "half-edge queries (rtcGetGeometryOppositeHalfEdge)");
  return RTC_INVALID_GEOMETRY_ID;
}

// Collision detection.
RTC_API void rtcCollide(RTCScene s, RTCScene, RTCCollideFunc, void*) { unsupported_on_scene(s, "collision detection (rtcCollide)"); }

// The BVH builder API (rtcore_builder.h).
RTC_API RTCBVH rtcNewBVH(RTCDevice d) {
  unsupported_on_device(d, "the BVH builder API (rtcNewBVH)");
  return nullptr;
}
RTC_API void* rtcBuildBVH(const struct RTCBuildArguments*) {
  unsupported_without_device("the BVH builder API (rtcBuildBVH)");
  return nullptr;
}
RTC_API void* rtcThreadLocalAlloc(RTCThreadLocalAllocator, size_t, size_t) {
  unsupported_without_device("the BVH builder API (rtcThreadLocalAlloc)");
  return nullptr;
}
RTC_API void rtcRetainBVH(RTCBVH) { unsupported_without_device("the BVH builder API (rtcRetainBVH)"); }
RTC_API void rtcReleaseBVH(RTCBVH) { unsupported_without_device("the BVH builder API (rtcReleaseBVH)"); }
// Not in the 3.13 header, but exported by libembree3.so.3 for old programs.
extern "C" __attribute__((visibility("default"))) void rtcMakeStaticBVH(RTCBVH) {
  unsupported_without_device("the BVH builder API (rtcMakeStaticBVH)");
}
