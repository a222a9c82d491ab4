// What every Embree-backed part of the bench shares: the device (with the
// bench's thread count and error reporting), the ray conversion, and the
// one-ray-at-a-time queries over batches split as rtaccel splits its own
// (ray_split.hpp). Included only by the files compiled with Embree
// (embree_tracer.cpp, embree_dynamic.cpp).
#pragma once

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/embree_tracer.hpp"
#include "bench/ray_split.hpp"
#include "rtaccel/accelerator.hpp"
#include "rtaccel/geometry.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::bench::embree {

// rtcCommitScene inside an arena of the requested size, as rtaccel's builders run.
inline void commit_scene(RTCScene scene, unsigned threads) {
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : int(threads));
  arena.execute([&] { rtcCommitScene(scene); });
}

inline RTCBuildQuality parse_quality(const std::string& name) {
  if (name == "low") return RTC_BUILD_QUALITY_LOW;
  if (name == "medium") return RTC_BUILD_QUALITY_MEDIUM;
  if (name == "high") return RTC_BUILD_QUALITY_HIGH;
  throw std::invalid_argument("unknown Embree build quality \"" + name + "\" (expected low, medium or high)");
}

inline std::string error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error " + std::to_string(int(code));
}

inline void set_ray(RTCRay& out, const Ray& ray) {
  out.org_x = ray.org.x;
  out.org_y = ray.org.y;
  out.org_z = ray.org.z;
  out.tnear = ray.tmin;
  out.dir_x = ray.dir.x;
  out.dir_y = ray.dir.y;
  out.dir_z = ray.dir.z;
  out.time = 0.0f;
  out.tfar = ray.tmax;
  out.mask = 0xFFFFFFFFu;
  out.id = 0;
  out.flags = 0;
}

inline void check_sizes(std::size_t rays, std::size_t results) {
  if (rays != results) {
    throw std::invalid_argument("embree batch: " + std::to_string(rays) + " rays but room for " +
                                std::to_string(results) + " results");
  }
}

// An RTCDevice made from EmbreeOptions (device_config plus "threads=N"),
// with its errors remembered for check().
class Device {
 public:
  explicit Device(const EmbreeOptions& options) {
    std::string config = options.device_config;
    if (options.threads != 0) {
      if (!config.empty()) config += ',';
      config += "threads=";
      config += std::to_string(options.threads);
    }
    device_ = rtcNewDevice(config.c_str());
    if (device_ == nullptr) {
      throw std::runtime_error("embree: rtcNewDevice(\"" + config + "\") failed: " +
                               error_name(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(device_, remember_error, &last_error_);
    rtcSetDeviceMemoryMonitorFunction(device_, count_bytes, &bytes_);
  }
  ~Device() { rtcReleaseDevice(device_); }
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  RTCDevice get() const { return device_; }
  // What the device holds now, by its memory monitor: structures and buffers.
  std::size_t bytes() const { return std::size_t(std::max<long long>(0, bytes_.load())); }

  // Throws std::runtime_error naming `step` when the device reports an error.
  void check(const char* step) {
    const RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE) return;
    const std::string message = last_error_.empty() ? error_name(code) : last_error_;
    last_error_.clear();
    throw std::runtime_error(std::string("embree: ") + step + " failed: " + message);
  }

 private:
  static void remember_error(void* user, RTCError code, const char* message) {
    auto* last = static_cast<std::string*>(user);
    *last = "Embree error " + std::to_string(int(code)) + (message ? std::string(": ") + message : std::string());
  }

  // Called from Embree's build threads, concurrently: an allocation (bytes >
  // 0, before it happens) or a release (bytes < 0, also for an allocation
  // that failed after it was announced).
  static bool count_bytes(void* user, ssize_t bytes, bool /*post*/) {
    static_cast<std::atomic<long long>*>(user)->fetch_add(bytes);
    return true;
  }

  RTCDevice device_ = nullptr;
  std::string last_error_;
  std::atomic<long long> bytes_{0};
};

// An RTCScene released with its owner; declared after the Device it was made
// on, so that it goes first.
class Scene {
 public:
  explicit Scene(Device& device) : scene_(rtcNewScene(device.get())) { device.check("rtcNewScene"); }
  ~Scene() {
    if (scene_ != nullptr) rtcReleaseScene(scene_);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  RTCScene get() const { return scene_; }

 private:
  RTCScene scene_ = nullptr;
};

// A triangle geometry over the mesh's valid triangles, committed, not yet
// attached: Embree's primID i is the mesh's triangle to_mesh[i]. The vertex
// buffer is Embree's own (allocated with the padding its SIMD loads need);
// `vertices` points into it for later updates. Null geometry when the mesh
// has no valid triangle.
struct TriangleGeometry {
  RTCGeometry geometry = nullptr;
  float* vertices = nullptr;
  std::vector<std::uint32_t> to_mesh;
};

inline TriangleGeometry new_triangle_geometry(Device& device, const TriangleMesh& mesh, RTCBuildQuality quality) {
  TriangleGeometry made;
  const MeshValidation validation = mesh.validate();
  made.to_mesh.reserve(validation.valid);
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    if (validation.flags[i] == TriangleFlag::valid) made.to_mesh.push_back(std::uint32_t(i));
  }
  if (made.to_mesh.empty()) return made;
  made.geometry = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
  device.check("rtcNewGeometry");
  rtcSetGeometryBuildQuality(made.geometry, quality);
  made.vertices = static_cast<float*>(rtcSetNewGeometryBuffer(made.geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                              RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                              mesh.positions.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      made.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), made.to_mesh.size()));
  if (made.vertices == nullptr || indices == nullptr) {
    rtcReleaseGeometry(made.geometry);
    device.check("rtcSetNewGeometryBuffer");
    throw std::runtime_error("embree: cannot allocate the geometry buffers");
  }
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    made.vertices[3 * v + 0] = mesh.positions[v].x;
    made.vertices[3 * v + 1] = mesh.positions[v].y;
    made.vertices[3 * v + 2] = mesh.positions[v].z;
  }
  for (std::size_t t = 0; t < made.to_mesh.size(); ++t) {
    const auto& tri = mesh.indices[made.to_mesh[t]];
    for (int k = 0; k < 3; ++k) indices[3 * t + std::size_t(k)] = tri[std::size_t(k)];
  }
  rtcCommitGeometry(made.geometry);
  return made;
}

// rtcIntersect1 per ray over the batch, on `threads` threads; `to_hit` turns
// Embree's answer into rtaccel's Hit.
template <class ToHit>
void intersect_each(RTCScene scene, unsigned threads, std::span<const Ray> rays, std::span<Hit> hits,
                    ToHit&& to_hit) {
  check_sizes(rays.size(), hits.size());
  for_each_ray(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (std::size_t i = begin; i < end; ++i) {
      RTCRayHit query;
      set_ray(query.ray, rays[i]);
      query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      query.hit.primID = RTC_INVALID_GEOMETRY_ID;
      query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &query);
      hits[i] = query.hit.geomID == RTC_INVALID_GEOMETRY_ID ? Hit{} : to_hit(query);
    }
  });
}

// rtcOccluded1 per ray over the batch, on `threads` threads.
inline void occluded_each(RTCScene scene, unsigned threads, std::span<const Ray> rays,
                          std::span<std::uint8_t> occluded) {
  check_sizes(rays.size(), occluded.size());
  for_each_ray(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (std::size_t i = begin; i < end; ++i) {
      RTCRay query;
      set_ray(query, rays[i]);
      rtcOccluded1(scene, &context, &query);
      occluded[i] = query.tfar == -std::numeric_limits<float>::infinity() ? 1 : 0;
    }
  });
}

// What every Embree tracer shares: a top-level scene on its own device,
// traced one ray at a time; `to_hit` turns Embree's answer into rtaccel's Hit.
class SceneTracer {
 public:
  explicit SceneTracer(const EmbreeOptions& options) : threads(options.threads), device(options), scene(device) {}

  template <class ToHit>
  void intersect(std::span<const Ray> rays, std::span<Hit> hits, ToHit&& to_hit) const {
    intersect_each(scene.get(), threads, rays, hits, to_hit);
  }

  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
    occluded_each(scene.get(), threads, rays, occluded);
  }

  void commit() {
    embree::commit_scene(scene.get(), threads);
    device.check("rtcCommitScene");
  }

  unsigned threads = 0;
  embree::Device device;
  embree::Scene scene;  // after device: released first
};

}  // namespace rtaccel::bench::embree
