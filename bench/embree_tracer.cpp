// Embree 3 as an rtaccel Accelerator (see embree_tracer.hpp). Only compiled
// when CMake finds Embree 3.
#include "bench/embree_tracer.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace rtaccel::bench {
namespace {

// The same grain as rtaccel's own batches (src/batch.hpp).
constexpr std::size_t kRaysPerTask = 256;

template <class RangeFunction>
void for_each_ray(unsigned threads, std::size_t count, RangeFunction&& trace_range) {
  if (threads == 1 || count <= kRaysPerTask) {
    trace_range(std::size_t{0}, count);
    return;
  }
  tbb::task_arena arena(threads == 0 ? tbb::task_arena::automatic : int(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kRaysPerTask),
                      [&](const tbb::blocked_range<std::size_t>& range) { trace_range(range.begin(), range.end()); });
  });
}

void remember_error(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  *last = "Embree error " + std::to_string(int(code)) + (message ? std::string(": ") + message : std::string());
}

RTCBuildQuality parse_quality(const std::string& name) {
  if (name == "low") return RTC_BUILD_QUALITY_LOW;
  if (name == "medium") return RTC_BUILD_QUALITY_MEDIUM;
  if (name == "high") return RTC_BUILD_QUALITY_HIGH;
  throw std::invalid_argument("unknown Embree build quality \"" + name + "\" (expected low, medium or high)");
}

class EmbreeTracer final : public Accelerator {
 public:
  EmbreeTracer(const TriangleMesh& mesh, const EmbreeOptions& options) : threads_(options.threads) {
    const RTCBuildQuality quality = parse_quality(options.quality);
    const auto start = std::chrono::steady_clock::now();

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

    const MeshValidation validation = mesh.validate();
    to_mesh_.reserve(validation.valid);
    for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
      if (validation.flags[i] == TriangleFlag::valid) to_mesh_.push_back(std::uint32_t(i));
    }

    scene_ = rtcNewScene(device_);
    check("rtcNewScene");
    rtcSetSceneFlags(scene_, options.robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene_, quality);
    if (!to_mesh_.empty()) {
      RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      check("rtcNewGeometry");
      rtcSetGeometryBuildQuality(geometry, quality);
      // rtcSetNewGeometryBuffer allocates with the padding Embree's SIMD loads need.
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
      auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), to_mesh_.size()));
      check("rtcSetNewGeometryBuffer");
      if (vertices == nullptr || indices == nullptr) {
        rtcReleaseGeometry(geometry);
        release();
        throw std::runtime_error("embree: cannot allocate the geometry buffers");
      }
      for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        vertices[3 * v + 0] = mesh.positions[v].x;
        vertices[3 * v + 1] = mesh.positions[v].y;
        vertices[3 * v + 2] = mesh.positions[v].z;
      }
      for (std::size_t t = 0; t < to_mesh_.size(); ++t) {
        const auto& tri = mesh.indices[to_mesh_[t]];
        for (int k = 0; k < 3; ++k) indices[3 * t + std::size_t(k)] = tri[std::size_t(k)];
      }
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene_, geometry);
      rtcReleaseGeometry(geometry);
    }
    // Commit inside an arena of the requested size, as rtaccel's builders run.
    tbb::task_arena arena(threads_ == 0 ? tbb::task_arena::automatic : int(threads_));
    arena.execute([&] { rtcCommitScene(scene_); });
    check("rtcCommitScene");

    stats_.accel = "embree";
    stats_.triangles = mesh.triangle_count();
    stats_.valid_triangles = to_mesh_.size();
    stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

  ~EmbreeTracer() override { release(); }
  EmbreeTracer(const EmbreeTracer&) = delete;
  EmbreeTracer& operator=(const EmbreeTracer&) = delete;

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    check_sizes(rays.size(), hits.size());
    for_each_ray(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (std::size_t i = begin; i < end; ++i) {
        RTCRayHit query;
        set_ray(query.ray, rays[i]);
        query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        query.hit.primID = RTC_INVALID_GEOMETRY_ID;
        query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &context, &query);
        Hit hit;
        if (query.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
          hit = Hit{query.ray.tfar, to_mesh_[query.hit.primID], query.hit.u, query.hit.v};
        }
        hits[i] = hit;
      }
    });
  }

  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    check_sizes(rays.size(), occluded.size());
    for_each_ray(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (std::size_t i = begin; i < end; ++i) {
        RTCRay query;
        set_ray(query, rays[i]);
        rtcOccluded1(scene_, &context, &query);
        // Embree marks an occluded ray by setting tfar to -inf.
        occluded[i] = query.tfar == -std::numeric_limits<float>::infinity() ? 1 : 0;
      }
    });
  }

  AccelStats stats() const override { return stats_; }

  void intersect_counting(std::span<const Ray>, std::span<Hit>, std::span<RayCost>) const override {
    throw std::logic_error("embree: per-ray traversal counts are not available");
  }

 private:
  static void set_ray(RTCRay& out, const Ray& ray) {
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

  static void check_sizes(std::size_t rays, std::size_t results) {
    if (rays != results) {
      throw std::invalid_argument("embree batch: " + std::to_string(rays) + " rays but room for " +
                                  std::to_string(results) + " results");
    }
  }

  static std::string error_name(RTCError code) {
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

  void check(const char* step) {
    const RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE) return;
    const std::string message = last_error_.empty() ? error_name(code) : last_error_;
    release();
    throw std::runtime_error(std::string("embree: ") + step + " failed: " + message);
  }

  void release() {
    if (scene_ != nullptr) rtcReleaseScene(scene_);
    if (device_ != nullptr) rtcReleaseDevice(device_);
    scene_ = nullptr;
    device_ = nullptr;
  }

  unsigned threads_ = 0;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<std::uint32_t> to_mesh_;  // Embree primID -> mesh triangle index
  std::string last_error_;
  AccelStats stats_;
};

}  // namespace

bool embree_available() { return true; }

std::string embree_version() { return RTC_VERSION_STRING; }

std::unique_ptr<Accelerator> make_embree_tracer(const TriangleMesh& mesh, const EmbreeOptions& options) {
  return std::make_unique<EmbreeTracer>(mesh, options);
}

}  // namespace rtaccel::bench
