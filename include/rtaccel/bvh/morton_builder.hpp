// A linear BVH (Lauterbach et al. 2009, "Fast BVH Construction on GPUs";
// Karras 2012): the triangles sorted along a Morton curve of their
// centroids, then every node split where its range's codes first differ,
// and the boxes gathered bottom up. Much faster to build than binned SAH (a
// radix sort, binary searches and one pass over the boxes, no binning), with
// a somewhat worse tree: the fast builder for structures rebuilt every
// frame. The wide BVHs take it with BuildOptions::wide_builder = "morton".
#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class MortonBuilder {
 public:
  // Uses threads and max_depth; leaves hold at most leaf_size triangles
  // (except at max_depth, or where codes coincide past it).
  explicit MortonBuilder(const BuildOptions& options, unsigned leaf_size = 4)
      : options_(options), leaf_size_(leaf_size == 0 ? 1 : leaf_size) {}
  Bvh2 build(const TriangleMesh& mesh, LeafData leaf_data = LeafData::corners_and_ids) const;

 private:
  BuildOptions options_;
  unsigned leaf_size_;
};

}  // namespace rtaccel::bvh
