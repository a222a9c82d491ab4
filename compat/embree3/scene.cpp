// The scene functions of rtcore_scene.h, except the ray queries
// (ray_queries.cpp, ray_streams.cpp).
#include "scene.hpp"

#include "errors.hpp"

namespace rtaccel::embree3 {

Scene::Scene(Device& device_) : device(&device_) {}
Scene::~Scene() = default;

const SceneAccel& committed_accel(const Scene& scene) {
  if (!scene.accel) fail(RTC_ERROR_INVALID_OPERATION, "scene not committed");
  return *scene.accel;
}

void Scene::commit() {
  std::lock_guard lock(mutex);
  bool changed = attachments_changed || !accel || core_quality != quality;
  for (std::size_t id = 0; id < std::max(geometries.size(), core_slots.size()) && !changed; ++id) {
    const Geometry* g = id < geometries.size() ? geometries[id].get() : nullptr;
    const CoreSlot* seen = id < core_slots.size() ? &core_slots[id] : nullptr;
    if (g != (seen ? seen->geometry : nullptr)) changed = true;
    else if (g && g->version != seen->version) changed = true;
    // An instanced scene may have been committed again since.
    else if (g && g->type == RTC_GEOMETRY_TYPE_INSTANCE && instanceable(*g) != seen->instanced_accel) changed = true;
  }
  if (!changed) return;
  accel = commit_core_scene(*this);
  attachments_changed = false;
}

}  // namespace rtaccel::embree3

using namespace rtaccel::embree3;

namespace {

template <class Result, class Body>
Result with_scene(RTCScene handle, Result fallback, Body&& body) {
  Scene* scene = from_handle(handle);
  try {
    return body(require(scene, "scene"));
  } catch (...) {
    report_current_exception(scene ? scene->device.get() : nullptr);
    return fallback;
  }
}

unsigned attach(Scene& scene, Geometry& geometry, unsigned id) {
  if (geometry.device.get() != scene.device.get()) fail(RTC_ERROR_INVALID_ARGUMENT, "geometry belongs to another device");
  std::lock_guard lock(scene.mutex);
  if (id == RTC_INVALID_GEOMETRY_ID) {
    if (!scene.free_ids.empty()) {
      id = *scene.free_ids.begin();
      scene.free_ids.erase(scene.free_ids.begin());
    } else {
      id = static_cast<unsigned>(scene.geometries.size());
      scene.geometries.emplace_back();
    }
  } else {
    // Ids are dense indices: an id far beyond the ones in use would make the
    // scene allocate for all ids below it.
    if (id > scene.geometries.size() + (1u << 24))
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcAttachGeometryByID: geometry ID " + std::to_string(id) + " is too large");
    if (id < scene.geometries.size() && scene.geometries[id])
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcAttachGeometryByID: geometry ID " + std::to_string(id) + " already in use");
    while (scene.geometries.size() <= id) {
      scene.free_ids.insert(static_cast<unsigned>(scene.geometries.size()));
      scene.geometries.emplace_back();
    }
    scene.free_ids.erase(id);
  }
  scene.geometries[id] = Ref<Geometry>(&geometry);
  scene.attachments_changed = true;
  return id;
}

}  // namespace

RTC_API RTCScene rtcNewScene(RTCDevice handle) {
  Device* device = from_handle(handle);
  try {
    return to_handle(new Scene(require(device, "device")));
  } catch (...) {
    report_current_exception(device);
    return nullptr;
  }
}

RTC_API RTCDevice rtcGetSceneDevice(RTCScene handle) {
  return with_scene(handle, RTCDevice(nullptr), [](Scene& s) {
    s.device->retain();  // documented: the caller gets a reference
    return to_handle(s.device.get());
  });
}

RTC_API void rtcRetainScene(RTCScene handle) {
  with_scene(handle, 0, [](Scene& s) { s.retain(); return 0; });
}

RTC_API void rtcReleaseScene(RTCScene handle) {
  with_scene(handle, 0, [](Scene& s) { s.release(); return 0; });
}

RTC_API unsigned int rtcAttachGeometry(RTCScene handle, RTCGeometry geometry) {
  return with_scene(handle, RTC_INVALID_GEOMETRY_ID, [geometry](Scene& s) {
    return attach(s, require(from_handle(geometry), "geometry"), RTC_INVALID_GEOMETRY_ID);
  });
}

RTC_API void rtcAttachGeometryByID(RTCScene handle, RTCGeometry geometry, unsigned int id) {
  with_scene(handle, 0, [geometry, id](Scene& s) {
    if (id == RTC_INVALID_GEOMETRY_ID) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcAttachGeometryByID: invalid geometry ID");
    attach(s, require(from_handle(geometry), "geometry"), id);
    return 0;
  });
}

RTC_API void rtcDetachGeometry(RTCScene handle, unsigned int id) {
  with_scene(handle, 0, [id](Scene& s) {
    std::lock_guard lock(s.mutex);
    if (id >= s.geometries.size() || !s.geometries[id])
      fail(RTC_ERROR_INVALID_OPERATION, "rtcDetachGeometry: invalid geometry ID " + std::to_string(id));
    s.geometries[id] = Ref<Geometry>();
    s.free_ids.insert(id);
    s.attachments_changed = true;
    return 0;
  });
}

RTC_API RTCGeometry rtcGetGeometry(RTCScene handle, unsigned int id) {
  return with_scene(handle, RTCGeometry(nullptr), [id](Scene& s) {
    if (id >= s.geometries.size() || !s.geometries[id])
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcGetGeometry: invalid geometry ID " + std::to_string(id));
    return to_handle(s.geometries[id].get());
  });
}

RTC_API RTCGeometry rtcGetGeometryThreadSafe(RTCScene handle, unsigned int id) {
  return with_scene(handle, RTCGeometry(nullptr), [id](Scene& s) {
    std::lock_guard lock(s.mutex);
    if (id >= s.geometries.size() || !s.geometries[id])
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcGetGeometryThreadSafe: invalid geometry ID " + std::to_string(id));
    return to_handle(s.geometries[id].get());
  });
}

RTC_API void rtcCommitScene(RTCScene handle) {
  with_scene(handle, 0, [](Scene& s) { s.commit(); return 0; });
}

// Every caller takes part in (or waits for) the same commit; Scene::commit
// serializes them and the later ones find nothing left to do.
RTC_API void rtcJoinCommitScene(RTCScene handle) {
  with_scene(handle, 0, [](Scene& s) { s.commit(); return 0; });
}

RTC_API void rtcSetSceneProgressMonitorFunction(RTCScene handle, RTCProgressMonitorFunction, void*) {
  // Accepted; builds report no progress (Embree documents the callback as optional to call).
  with_scene(handle, 0, [](Scene&) { return 0; });
}

RTC_API void rtcSetSceneBuildQuality(RTCScene handle, enum RTCBuildQuality quality) {
  with_scene(handle, 0, [quality](Scene& s) {
    if (quality != RTC_BUILD_QUALITY_LOW && quality != RTC_BUILD_QUALITY_MEDIUM && quality != RTC_BUILD_QUALITY_HIGH)
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcSetSceneBuildQuality: invalid build quality");
    std::lock_guard lock(s.mutex);
    if (s.quality != quality) s.attachments_changed = true;
    s.quality = quality;
    return 0;
  });
}

RTC_API void rtcSetSceneFlags(RTCScene handle, enum RTCSceneFlags flags) {
  with_scene(handle, 0, [flags](Scene& s) {
    std::lock_guard lock(s.mutex);
    if (s.flags != flags) s.attachments_changed = true;
    s.flags = flags;
    return 0;
  });
}

RTC_API enum RTCSceneFlags rtcGetSceneFlags(RTCScene handle) {
  return with_scene(handle, RTC_SCENE_FLAG_NONE, [](Scene& s) { return s.flags; });
}

RTC_API void rtcGetSceneBounds(RTCScene handle, struct RTCBounds* out) {
  with_scene(handle, 0, [out](Scene& s) {
    require(out, "bounds");
    const rtaccel::Aabb box = committed_accel(s).bounds;
    *out = RTCBounds{box.min.x, box.min.y, box.min.z, 0.0f, box.max.x, box.max.y, box.max.z, 0.0f};
    return 0;
  });
}

// Without motion blur the scene does not move: both ends are the same box.
RTC_API void rtcGetSceneLinearBounds(RTCScene handle, struct RTCLinearBounds* out) {
  with_scene(handle, 0, [out](Scene& s) {
    require(out, "bounds");
    const rtaccel::Aabb box = committed_accel(s).bounds;
    out->bounds0 = RTCBounds{box.min.x, box.min.y, box.min.z, 0.0f, box.max.x, box.max.y, box.max.z, 0.0f};
    out->bounds1 = out->bounds0;
    return 0;
  });
}
