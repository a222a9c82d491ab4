// An Accelerator whose batch queries call another one once per ray: the
// single-ray side of the goal table (rtcIntersect1's counterpart). The rays
// are split over threads as Embree's one-ray loop splits them
// (ray_split.hpp), and each call passes a batch of one, which the library
// traces on the calling thread. The Accelerator interface has no
// intersect(const Ray&) of its own; this is the one place to call it once
// it has.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>

#include "bench/ray_split.hpp"
#include "rtaccel/accelerator.hpp"

namespace rtaccel::bench {

class OneRayPerCall final : public Accelerator {
 public:
  OneRayPerCall(const Accelerator& accel, unsigned threads) : accel_(accel), threads_(threads) {}

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    check_sizes(rays.size(), hits.size());
    for_each_ray(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) accel_.intersect(rays.subspan(i, 1), hits.subspan(i, 1));
    });
  }

  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    check_sizes(rays.size(), occluded.size());
    for_each_ray(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) accel_.occluded(rays.subspan(i, 1), occluded.subspan(i, 1));
    });
  }

  AccelStats stats() const override { return accel_.stats(); }

  void intersect_counting(std::span<const Ray>, std::span<Hit>, std::span<RayCost>) const override {
    throw std::logic_error("one ray per call: per-ray traversal counts are not available");
  }

 private:
  static void check_sizes(std::size_t rays, std::size_t results) {
    if (rays != results) throw std::invalid_argument("one ray per call: as many results as rays are needed");
  }

  const Accelerator& accel_;
  unsigned threads_;
};

}  // namespace rtaccel::bench
