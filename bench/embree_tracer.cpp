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
      : threads_(options.threads), device_(options), scene_(device_) {
    const RTCBuildQuality quality = embree::parse_quality(options.quality);
    rtcSetSceneFlags(scene_.get(), options.robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene_.get(), quality);
    embree::TriangleGeometry geometry = embree::new_triangle_geometry(device_, mesh, quality);
    to_mesh_ = std::move(geometry.to_mesh);
    if (geometry.geometry != nullptr) {
      rtcAttachGeometry(scene_.get(), geometry.geometry);
      rtcReleaseGeometry(geometry.geometry);
    }
    embree::commit_scene(scene_.get(), threads_);
    device_.check("rtcCommitScene");

    stats_.accel = "embree";
    stats_.triangles = mesh.triangle_count();
    stats_.valid_triangles = to_mesh_.size();
    stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    embree::check_sizes(rays.size(), hits.size());
    embree::for_each_ray(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (std::size_t i = begin; i < end; ++i) {
        RTCRayHit query;
        embree::set_ray(query.ray, rays[i]);
        query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        query.hit.primID = RTC_INVALID_GEOMETRY_ID;
        query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_.get(), &context, &query);
        Hit hit;
        if (query.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
          hit = Hit{query.ray.tfar, to_mesh_[query.hit.primID], query.hit.u, query.hit.v};
        }
        hits[i] = hit;
      }
    });
  }

  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    embree::check_sizes(rays.size(), occluded.size());
    embree::for_each_ray(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (std::size_t i = begin; i < end; ++i) {
        RTCRay query;
        embree::set_ray(query, rays[i]);
        rtcOccluded1(scene_.get(), &context, &query);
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
  unsigned threads_ = 0;
  embree::Device device_;
  embree::Scene scene_;                 // after device_: released first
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
