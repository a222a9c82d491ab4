// Parallel locally-ordered clustering (PLOC; Meister and Bittner 2018,
// "Parallel Locally-Ordered Clustering for Bounding Volume Hierarchy
// Construction"): a bottom-up build. The triangles are sorted along a Morton
// curve and each starts as a cluster. Every round, each cluster finds its
// nearest neighbour among the `search_radius` clusters on either side in that
// order, the distance being the surface area of the two clusters' union
// (Walter et al. 2008's agglomerative clustering, restricted to a window);
// clusters that are each other's nearest merge under a new node. Rounds
// repeat until one cluster is left. The tree is close to a binned SAH build's
// at a fraction of its time: the fast builder for rebuilt structures. The
// wide BVHs take it with BuildOptions::wide_builder = "ploc".
#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class PlocBuilder {
 public:
  // Uses threads and max_depth. The leaves hold one triangle each. A tree
  // that would be deeper than max_depth, or a mesh whose box has no finite
  // surface area (coordinates near the float range), is built by
  // MortonBuilder instead, with leaves of up to 8 triangles.
  explicit PlocBuilder(const BuildOptions& options, unsigned leaf_block = 1, unsigned search_radius = 16)
      : options_(options),
        leaf_block_(leaf_block == 0 ? 1 : leaf_block),
        search_radius_(search_radius == 0 ? 1 : search_radius) {}
  Bvh2 build(const TriangleMesh& mesh) const;

 private:
  BuildOptions options_;
  unsigned leaf_block_;
  unsigned search_radius_;
};

}  // namespace rtaccel::bvh
