// One Accelerator implementation for every structure: a structure is plain
// data with inline single-ray queries; this adapter adds the batch loops, the
// thread count and the triangle-test choice.
#pragma once

#include <utility>

#include "batch.hpp"
#include "rtaccel/accelerator.hpp"

namespace rtaccel::detail {

template <class Structure>
class StructureAccelerator final : public Accelerator {
 public:
  StructureAccelerator(Structure structure, const BuildOptions& options, AccelStats stats)
      : structure_(std::move(structure)), threads_(options.threads), test_(options.triangle_test), stats_(std::move(stats)) {
    stats_.triangle_test = to_string(test_);
  }

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    with_triangle_test(test_, [&]<class Test>() { intersect_batch<Test>(structure_, threads_, rays, hits); });
  }
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    with_triangle_test(test_, [&]<class Test>() { occluded_batch<Test>(structure_, threads_, rays, occluded); });
  }
  void intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const override {
    with_triangle_test(test_,
                       [&]<class Test>() { intersect_counting_batch<Test>(structure_, threads_, rays, hits, costs); });
  }
  AccelStats stats() const override { return stats_; }

 private:
  Structure structure_;
  unsigned threads_;
  TriangleTest test_;
  AccelStats stats_;
};

}  // namespace rtaccel::detail
