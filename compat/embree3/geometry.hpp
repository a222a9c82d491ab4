// RTCGeometry: the state an application sets on a geometry. Triangle, quad,
// user and instance geometries are implemented; every other type Embree declares
// can be created (so ids, user data and reference counts behave), but any
// operation that needs its implementation fails with INVALID_OPERATION.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "buffer.hpp"
#include "errors.hpp"
#include "ref_counted.hpp"
#include "transform.hpp"

namespace rtaccel::embree3 {

struct Scene;

// One bound buffer: where element i lives and how it is laid out.
struct BufferView {
  Ref<Buffer> buffer;
  RTCFormat format = RTC_FORMAT_UNDEFINED;
  std::size_t offset = 0, stride = 0, count = 0;

  const std::byte* element(std::size_t i) const { return buffer->data + offset + i * stride; }
};

bool is_supported_type(RTCGeometryType type);
// "curve geometry", "subdivision geometry", ...: the feature named in errors.
std::string type_feature_name(RTCGeometryType type);
bool is_known_type(RTCGeometryType type);

struct Geometry final : RefCounted {
  Geometry(Device& device, RTCGeometryType type);

  Ref<Device> device;
  const RTCGeometryType type;

  // Keyed by (buffer type, slot).
  std::map<std::pair<RTCBufferType, unsigned>, BufferView> buffers;
  unsigned vertex_attribute_count = 0;
  unsigned mask = 0xFFFFFFFFu;
  RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM;
  void* user_data = nullptr;
  RTCFilterFunctionN intersect_filter = nullptr;
  RTCFilterFunctionN occluded_filter = nullptr;
  RTCPointQueryFunction point_query_function = nullptr;
  std::atomic<bool> enabled{true};

  // User geometry (rtcSetGeometryUserPrimitiveCount and the three callbacks).
  unsigned user_primitive_count = 0;
  RTCBoundsFunction bounds_function = nullptr;
  void* bounds_user_data = nullptr;
  RTCIntersectFunctionN intersect_function = nullptr;
  RTCOccludedFunctionN occluded_function = nullptr;

  // Instances.
  Ref<Scene> instanced_scene;
  Affine3 local_to_world;

  // Bumped by every change a scene commit must see; `topology_version` only
  // by changes a refit cannot absorb (anything but new vertex positions).
  std::atomic<std::uint64_t> version{1};
  bool pending_topology = true;     // set by changes since the last rtcCommitGeometry
  unsigned time_step_count = 1;
  std::atomic<std::uint64_t> topology_version{1};
  void changed(bool vertices_only) {
    version.fetch_add(1, std::memory_order_relaxed);
    if (!vertices_only) topology_version.fetch_add(1, std::memory_order_relaxed);
  }

  const BufferView* find_buffer(RTCBufferType buffer_type, unsigned slot) const {
    const auto found = buffers.find({buffer_type, slot});
    return found == buffers.end() ? nullptr : &found->second;
  }
  // Throws INVALID_OPERATION naming the feature when the type is not implemented.
  void require_supported(const char* operation) const;
};

inline Geometry* from_handle(RTCGeometry handle) { return reinterpret_cast<Geometry*>(handle); }
inline RTCGeometry to_handle(Geometry* geometry) { return reinterpret_cast<RTCGeometry>(geometry); }

// Runs `body` on a non-null geometry and reports what it throws to the
// geometry's device: the shape of every rtc*Geometry* entry point.
template <class Body>
void with_geometry(RTCGeometry handle, Body&& body) {
  Geometry* geometry = from_handle(handle);
  try {
    body(require(geometry, "geometry"));
  } catch (...) {
    report_current_exception(geometry ? geometry->device.get() : nullptr);
  }
}

}  // namespace rtaccel::embree3
