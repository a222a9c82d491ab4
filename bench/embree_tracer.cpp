// Embree 3 as an rtaccel EmbreeScene (see embree_tracer.hpp). Only compiled
// when CMake finds Embree 3.
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/embree_common.hpp"
#include "bench/embree_query_forms.hpp"
#include "bench/embree_tracer.hpp"

namespace rtaccel::bench {
namespace {

class TriangleScene final : public EmbreeScene {
 public:
  TriangleScene(const TriangleMesh& mesh, const EmbreeOptions& options, std::chrono::steady_clock::time_point start)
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

    const RTCDevice device = tracer_.device.get();
    packet8_ = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) != 0;
    packet16_ = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
    stream_ = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED) != 0;

    stats_.accel = "embree";
    stats_.triangles = mesh.triangle_count();
    stats_.valid_triangles = to_mesh_.size();
    stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

  bool supports(EmbreeQuery query) const override {
    switch (query) {
      case EmbreeQuery::single: return true;
      case EmbreeQuery::packet8: return packet8_;
      case EmbreeQuery::packet16: return packet16_;
      case EmbreeQuery::stream_coherent:
      case EmbreeQuery::stream_incoherent: return stream_;
    }
    return false;
  }

  void intersect(EmbreeQuery query, unsigned threads, std::span<const Ray> rays, std::span<Hit> hits) const override {
    check_supported(query);
    const RTCScene scene = tracer_.scene.get();
    const auto to_hit = [&](float t, unsigned prim, float u, float v) { return Hit{t, to_mesh_[prim], u, v}; };
    switch (query) {
      case EmbreeQuery::single:
        embree::intersect_each(scene, threads, rays, hits, [&](const RTCRayHit& answer) {
          return to_hit(answer.ray.tfar, answer.hit.primID, answer.hit.u, answer.hit.v);
        });
        return;
      case EmbreeQuery::packet8: embree::intersect_packets<8>(scene, threads, rays, hits, to_hit); return;
      case EmbreeQuery::packet16: embree::intersect_packets<16>(scene, threads, rays, hits, to_hit); return;
      case EmbreeQuery::stream_coherent:
        embree::intersect_stream(scene, RTC_INTERSECT_CONTEXT_FLAG_COHERENT, threads, rays, hits, to_hit);
        return;
      case EmbreeQuery::stream_incoherent:
        embree::intersect_stream(scene, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT, threads, rays, hits, to_hit);
        return;
    }
  }

  void occluded(EmbreeQuery query, unsigned threads, std::span<const Ray> rays,
                std::span<std::uint8_t> occluded) const override {
    check_supported(query);
    const RTCScene scene = tracer_.scene.get();
    switch (query) {
      case EmbreeQuery::single: embree::occluded_each(scene, threads, rays, occluded); return;
      case EmbreeQuery::packet8: embree::occluded_packets<8>(scene, threads, rays, occluded); return;
      case EmbreeQuery::packet16: embree::occluded_packets<16>(scene, threads, rays, occluded); return;
      case EmbreeQuery::stream_coherent:
        embree::occluded_stream(scene, RTC_INTERSECT_CONTEXT_FLAG_COHERENT, threads, rays, occluded);
        return;
      case EmbreeQuery::stream_incoherent:
        embree::occluded_stream(scene, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT, threads, rays, occluded);
        return;
    }
  }

  AccelStats stats() const override { return stats_; }
  std::size_t device_bytes() const override { return tracer_.device.bytes(); }

 private:
  void check_supported(EmbreeQuery query) const {
    if (!supports(query)) {
      throw std::invalid_argument(std::string("embree: the device has no native ") + to_string(query) + " queries");
    }
  }

  embree::SceneTracer tracer_;
  std::vector<std::uint32_t> to_mesh_;  // Embree primID -> mesh triangle index
  bool packet8_ = false, packet16_ = false, stream_ = false;
  AccelStats stats_;
};

}  // namespace

bool embree_available() { return true; }

std::string embree_version() { return RTC_VERSION_STRING; }

std::shared_ptr<const EmbreeScene> make_embree_scene(const TriangleMesh& mesh, const EmbreeOptions& options) {
  // The quality is checked before a device is made; the build time covers device creation.
  embree::parse_quality(options.quality);
  return std::make_shared<TriangleScene>(mesh, options, std::chrono::steady_clock::now());
}

}  // namespace rtaccel::bench
