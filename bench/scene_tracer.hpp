// A committed rtaccel::Scene behind the Accelerator interface, so that the
// ray generators (which find primary hits through an Accelerator) and the
// bench's timing code treat a scene like any single structure.
#pragma once

#include <stdexcept>

#include "rtaccel/scene.hpp"

namespace rtaccel::bench {

class SceneTracer final : public Accelerator {
 public:
  explicit SceneTracer(const Scene& scene) : scene_(scene) {}
  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override { scene_.intersect(rays, hits); }
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    scene_.occluded(rays, occluded);
  }
  AccelStats stats() const override {
    AccelStats stats;
    stats.accel = "scene";
    stats.triangles = scene_.stats().triangles;
    return stats;
  }
  void intersect_counting(std::span<const Ray>, std::span<Hit>, std::span<RayCost>) const override {
    throw std::logic_error("scene: per-ray traversal counts are not available");
  }

 private:
  const Scene& scene_;
};

}  // namespace rtaccel::bench
