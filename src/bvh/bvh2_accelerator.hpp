#pragma once

#include <string>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

// Any Bvh2, whichever builder made it, behind the Accelerator interface.
class Bvh2Accelerator final : public Accelerator {
 public:
  Bvh2Accelerator(std::string name, Bvh2 bvh, const TriangleMesh& mesh, const BuildOptions& options,
                  double build_ms);
  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;
  AccelStats stats() const override { return stats_; }
  void intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const override;

 private:
  Bvh2 bvh_;
  unsigned threads_;
  AccelStats stats_;
};

}  // namespace rtaccel::bvh
