// Binned surface-area-heuristic builder, after Wald 2007, "On fast
// construction of SAH-based bounding volume hierarchies": at each node the
// centroids are sorted into equal-width bins along all three axes and the
// cheapest of the bin boundaries (by SAH) becomes the split.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class BinnedSahBuilder {
 public:
  // Uses sah_bins, sah_traversal_cost, sah_triangle_cost, sah_max_leaf_size (a
  // leaf never holds more triangles, except at max_depth) and max_depth.
  // leaf_block: triangles the leaf test takes at once (the wide BVHs' packs
  // of 4); the SAH counts a leaf's triangles rounded up to whole blocks, as
  // Embree's builders do, since a part-filled block costs a full test, and a
  // node of at most one block's triangles (and sah_max_leaf_size) is a leaf.
  explicit BinnedSahBuilder(const BuildOptions& options, unsigned leaf_block = 1)
      : options_(options), leaf_block_(leaf_block == 0 ? 1 : leaf_block) {}
  Bvh2 build(const TriangleMesh& mesh, LeafData leaf_data = LeafData::corners_and_ids) const;
  // A tree over arbitrary boxes (a scene's instances, a user's primitives):
  // boxes that are empty or not finite are left out; leaf_order receives
  // the box indices in leaf order, which the leaves' first_index and
  // triangle_count index. The nodes carry the same pad as a mesh's.
  std::vector<Bvh2Node> build(std::span<const Aabb> boxes, std::vector<std::uint32_t>& leaf_order) const;

 private:
  BuildOptions options_;
  unsigned leaf_block_;
};

}  // namespace rtaccel::bvh
