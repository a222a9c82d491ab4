// The geometry functions of rtcore_geometry.h, except buffers
// (geometry_buffers.cpp) and interpolation (interpolate.cpp).
#include "geometry.hpp"

#include "errors.hpp"
#include "scene.hpp"

namespace rtaccel::embree3 {

bool is_supported_type(RTCGeometryType type) {
  return type == RTC_GEOMETRY_TYPE_TRIANGLE || type == RTC_GEOMETRY_TYPE_QUAD || type == RTC_GEOMETRY_TYPE_INSTANCE ||
         type == RTC_GEOMETRY_TYPE_USER;
}

bool is_known_type(RTCGeometryType type) {
  switch (type) {
    case RTC_GEOMETRY_TYPE_TRIANGLE: case RTC_GEOMETRY_TYPE_QUAD: case RTC_GEOMETRY_TYPE_GRID:
    case RTC_GEOMETRY_TYPE_SUBDIVISION: case RTC_GEOMETRY_TYPE_CONE_LINEAR_CURVE:
    case RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE: case RTC_GEOMETRY_TYPE_FLAT_LINEAR_CURVE:
    case RTC_GEOMETRY_TYPE_ROUND_BEZIER_CURVE: case RTC_GEOMETRY_TYPE_FLAT_BEZIER_CURVE:
    case RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_BEZIER_CURVE: case RTC_GEOMETRY_TYPE_ROUND_BSPLINE_CURVE:
    case RTC_GEOMETRY_TYPE_FLAT_BSPLINE_CURVE: case RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_BSPLINE_CURVE:
    case RTC_GEOMETRY_TYPE_ROUND_HERMITE_CURVE: case RTC_GEOMETRY_TYPE_FLAT_HERMITE_CURVE:
    case RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_HERMITE_CURVE: case RTC_GEOMETRY_TYPE_SPHERE_POINT:
    case RTC_GEOMETRY_TYPE_DISC_POINT: case RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT:
    case RTC_GEOMETRY_TYPE_ROUND_CATMULL_ROM_CURVE: case RTC_GEOMETRY_TYPE_FLAT_CATMULL_ROM_CURVE:
    case RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_CATMULL_ROM_CURVE: case RTC_GEOMETRY_TYPE_USER:
    case RTC_GEOMETRY_TYPE_INSTANCE:
      return true;
  }
  return false;
}

std::string type_feature_name(RTCGeometryType type) {
  switch (type) {
    case RTC_GEOMETRY_TYPE_TRIANGLE: return "triangle geometry";
    case RTC_GEOMETRY_TYPE_QUAD: return "quad geometry";
    case RTC_GEOMETRY_TYPE_INSTANCE: return "instance geometry";
    case RTC_GEOMETRY_TYPE_GRID: return "grid geometry";
    case RTC_GEOMETRY_TYPE_SUBDIVISION: return "subdivision geometry";
    case RTC_GEOMETRY_TYPE_USER: return "user geometry";
    case RTC_GEOMETRY_TYPE_SPHERE_POINT: case RTC_GEOMETRY_TYPE_DISC_POINT:
    case RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT: return "point geometry";
    default: return "curve geometry";
  }
}

Geometry::Geometry(Device& device_, RTCGeometryType type_) : device(&device_), type(type_) {}

void Geometry::require_supported(const char* operation) const {
  if (!is_supported_type(type)) fail_unsupported(type_feature_name(type) + " (" + operation + ")");
}

}  // namespace rtaccel::embree3

using namespace rtaccel::embree3;

RTC_API RTCGeometry rtcNewGeometry(RTCDevice handle, enum RTCGeometryType type) {
  Device* device = from_handle(handle);
  try {
    require(device, "device");
    if (!is_known_type(type))
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcNewGeometry: unknown geometry type " + std::to_string(int(type)));
    return to_handle(new Geometry(*device, type));
  } catch (...) {
    report_current_exception(device);
    return nullptr;
  }
}

RTC_API void rtcRetainGeometry(RTCGeometry handle) {
  with_geometry(handle, [](Geometry& g) { g.retain(); });
}

RTC_API void rtcReleaseGeometry(RTCGeometry handle) {
  with_geometry(handle, [](Geometry& g) { g.release(); });
}

RTC_API void rtcCommitGeometry(RTCGeometry handle) {
  with_geometry(handle, [](Geometry& g) {
    // An unsupported type with nothing bound is an empty geometry, which a
    // scene may hold; once it has data, its implementation would be needed.
    if (!is_supported_type(g.type) && !g.buffers.empty()) g.require_supported("rtcCommitGeometry");
    if (g.time_step_count > 1 && !g.buffers.empty())
      fail_unsupported("motion blur (" + std::to_string(g.time_step_count) + " time steps)");
    g.changed(/*vertices_only=*/!g.pending_topology);
    g.pending_topology = false;
  });
}

RTC_API void rtcEnableGeometry(RTCGeometry handle) {
  with_geometry(handle, [](Geometry& g) {
    if (!g.enabled.exchange(true)) g.changed(false);
  });
}

RTC_API void rtcDisableGeometry(RTCGeometry handle) {
  with_geometry(handle, [](Geometry& g) {
    if (g.enabled.exchange(false)) g.changed(false);
  });
}

RTC_API void rtcSetGeometryTimeStepCount(RTCGeometry handle, unsigned int count) {
  with_geometry(handle, [count](Geometry& g) {
    if (count == 0 || count > RTC_MAX_TIME_STEP_COUNT)
      fail(RTC_ERROR_INVALID_OPERATION, "rtcSetGeometryTimeStepCount: invalid time step count " + std::to_string(count));
    // Accepted as state (an empty geometry may carry it); bound data with
    // more than one time step is refused where it would be used.
    g.time_step_count = count;
    g.pending_topology = true;
  });
}

RTC_API void rtcSetGeometryTimeRange(RTCGeometry handle, float start, float end) {
  with_geometry(handle, [start, end](Geometry&) {
    if (!(start <= end)) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcSetGeometryTimeRange: start > end");
  });
}

RTC_API void rtcSetGeometryVertexAttributeCount(RTCGeometry handle, unsigned int count) {
  with_geometry(handle, [count](Geometry& g) {
    if (g.type == RTC_GEOMETRY_TYPE_INSTANCE)
      fail(RTC_ERROR_INVALID_OPERATION, "rtcSetGeometryVertexAttributeCount: an instance has no vertex attributes");
    g.vertex_attribute_count = count;
  });
}

RTC_API void rtcSetGeometryMask(RTCGeometry handle, unsigned int mask) {
  with_geometry(handle, [mask](Geometry& g) { g.mask = mask; });
}

RTC_API void rtcSetGeometryBuildQuality(RTCGeometry handle, enum RTCBuildQuality quality) {
  with_geometry(handle, [quality](Geometry& g) {
    if (quality < RTC_BUILD_QUALITY_LOW || quality > RTC_BUILD_QUALITY_REFIT)
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcSetGeometryBuildQuality: invalid build quality");
    g.quality = quality;
  });
}

RTC_API void rtcSetGeometryIntersectFilterFunction(RTCGeometry handle, RTCFilterFunctionN filter) {
  with_geometry(handle, [filter](Geometry& g) {
    if (g.type == RTC_GEOMETRY_TYPE_INSTANCE)
      fail(RTC_ERROR_INVALID_OPERATION, "filter functions not supported for instances");
    g.intersect_filter = filter;
  });
}

RTC_API void rtcSetGeometryOccludedFilterFunction(RTCGeometry handle, RTCFilterFunctionN filter) {
  with_geometry(handle, [filter](Geometry& g) {
    if (g.type == RTC_GEOMETRY_TYPE_INSTANCE)
      fail(RTC_ERROR_INVALID_OPERATION, "filter functions not supported for instances");
    g.occluded_filter = filter;
  });
}

RTC_API void rtcSetGeometryUserData(RTCGeometry handle, void* ptr) {
  with_geometry(handle, [ptr](Geometry& g) { g.user_data = ptr; });
}

RTC_API void* rtcGetGeometryUserData(RTCGeometry handle) {
  void* result = nullptr;
  with_geometry(handle, [&result](Geometry& g) { result = g.user_data; });
  return result;
}

RTC_API void rtcSetGeometryInstancedScene(RTCGeometry handle, RTCScene scene) {
  with_geometry(handle, [scene](Geometry& g) {
    if (g.type != RTC_GEOMETRY_TYPE_INSTANCE)
      fail(RTC_ERROR_INVALID_OPERATION, "rtcSetGeometryInstancedScene: geometry is not an instance");
    g.instanced_scene = Ref<Scene>(from_handle(scene));
    g.pending_topology = true;
  });
}

RTC_API void rtcSetGeometryTransform(RTCGeometry handle, unsigned int time_step, enum RTCFormat format, const void* xfm) {
  with_geometry(handle, [=](Geometry& g) {
    if (g.type != RTC_GEOMETRY_TYPE_INSTANCE)
      fail(RTC_ERROR_INVALID_OPERATION, "rtcSetGeometryTransform: geometry is not an instance");
    if (time_step != 0) fail_unsupported("motion blur (instance transform time step " + std::to_string(time_step) + ")");
    g.local_to_world = read_transform(format, xfm);
  });
}

RTC_API void rtcSetGeometryTransformQuaternion(RTCGeometry handle, unsigned int time_step,
                                               const struct RTCQuaternionDecomposition* qd) {
  with_geometry(handle, [=](Geometry& g) {
    if (g.type != RTC_GEOMETRY_TYPE_INSTANCE)
      fail(RTC_ERROR_INVALID_OPERATION, "rtcSetGeometryTransformQuaternion: geometry is not an instance");
    if (qd == nullptr) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcSetGeometryTransformQuaternion: NULL decomposition");
    if (time_step != 0) fail_unsupported("motion blur (instance transform time step " + std::to_string(time_step) + ")");
    g.local_to_world = quaternion_transform(*qd);
  });
}

RTC_API void rtcGetGeometryTransform(RTCGeometry handle, float, enum RTCFormat format, void* xfm) {
  with_geometry(handle, [=](Geometry& g) {
    if (g.type != RTC_GEOMETRY_TYPE_INSTANCE)
      fail(RTC_ERROR_INVALID_OPERATION, "rtcGetGeometryTransform: geometry is not an instance");
    write_transform(g.local_to_world, format, xfm);
  });
}
