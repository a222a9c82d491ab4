// Binned surface-area-heuristic builder, after Wald 2007, "On fast
// construction of SAH-based bounding volume hierarchies": at each node the
// centroids are sorted into equal-width bins along all three axes and the
// cheapest of the bin boundaries (by SAH) becomes the split.
#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class BinnedSahBuilder {
 public:
  // Uses sah_bins, sah_traversal_cost, sah_triangle_cost, sah_max_leaf_size (a
  // leaf never holds more triangles, except at max_depth) and max_depth.
  explicit BinnedSahBuilder(const BuildOptions& options) : options_(options) {}
  Bvh2 build(const TriangleMesh& mesh) const;

 private:
  BuildOptions options_;
};

}  // namespace rtaccel::bvh
