// Embree 3 as an rtaccel Accelerator (see embree_tracer.hpp). Only compiled
// when CMake finds Embree 3.
#include "bench/embree_tracer.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/embree_common.hpp"

namespace rtaccel::bench {
namespace {

class EmbreeTracer final : public Accelerator {
 public:
  EmbreeTracer(const TriangleMesh& mesh, const EmbreeOptions& options, std::chrono::steady_clock::time_point start)
      : tracer_(options) {
    const RTCBuildQuality quality = embree::parse_quality(options.quality);
    RTCScene scene = tracer_.scene.get();
    rtcSetSceneFlags(scene, options.robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene, quality);
    embree::TriangleGeometry geometry = embree::new_triangle_geometry(tracer_.device, mesh, quality);
    to_mesh_ = std::move(geometry.to_mesh);
    if (geometry.geometry != nullptr) {
      rtcAttachGeometry(scene, geometry.geometry);
      rtcReleaseGeometry(geometry.geometry);
    }
    tracer_.commit();

    stats_.accel = "embree";
    stats_.triangles = mesh.triangle_count();
    stats_.valid_triangles = to_mesh_.size();
    stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    tracer_.intersect(rays, hits, [&](const RTCRayHit& query) {
      return Hit{query.ray.tfar, to_mesh_[query.hit.primID], query.hit.u, query.hit.v};
    });
  }

  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    tracer_.occluded(rays, occluded);
  }

  AccelStats stats() const override { return stats_; }

  void intersect_counting(std::span<const Ray>, std::span<Hit>, std::span<RayCost>) const override {
    throw std::logic_error("embree: per-ray traversal counts are not available");
  }

 private:
  embree::SceneTracer tracer_;
  std::vector<std::uint32_t> to_mesh_;  // Embree primID -> mesh triangle index
  AccelStats stats_;
};

}  // namespace

bool embree_available() { return true; }

std::string embree_version() { return RTC_VERSION_STRING; }

std::unique_ptr<Accelerator> make_embree_tracer(const TriangleMesh& mesh, const EmbreeOptions& options) {
  // The quality is checked before a device is made; the build time covers device creation.
  embree::parse_quality(options.quality);
  return std::make_unique<EmbreeTracer>(mesh, options, std::chrono::steady_clock::now());
}

}  // namespace rtaccel::bench
