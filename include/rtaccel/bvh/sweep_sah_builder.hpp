// Full-sweep surface-area-heuristic builder (MacDonald and Booth 1990, "Heuristics
// for ray tracing using space subdivision"; Wald 2007 compares it with
// binning): at each node every position between two consecutive centroids,
// along each axis, is a candidate split, and the cheapest by SAH wins. The
// centroids are sorted once per axis; each split partitions the three sorted
// index lists stably, so the build is O(n log n) in all. Slower to build than
// BinnedSahBuilder, and its trees cost no more by the SAH on typical scenes.
#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class SweepSahBuilder {
 public:
  // Uses sah_traversal_cost, sah_triangle_cost, sah_max_leaf_size (a leaf
  // never holds more triangles, except at max_depth), max_depth and threads;
  // the same leaf rules as BinnedSahBuilder. The tree is the same for every
  // thread count.
  explicit SweepSahBuilder(const BuildOptions& options) : options_(options) {}
  Bvh2 build(const TriangleMesh& mesh) const;

 private:
  BuildOptions options_;
};

}  // namespace rtaccel::bvh
