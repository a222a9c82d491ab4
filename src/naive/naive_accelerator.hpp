#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/naive/naive.hpp"

namespace rtaccel::naive {

class NaiveAccelerator final : public Accelerator {
 public:
  NaiveAccelerator(const TriangleMesh& mesh, const BuildOptions& options);
  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;
  AccelStats stats() const override { return stats_; }
  void intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const override;

 private:
  TriangleList list_;
  unsigned threads_;
  AccelStats stats_;
};

}  // namespace rtaccel::naive
