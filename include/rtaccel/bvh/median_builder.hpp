// Object-median split: halve the node's triangles by centroid along the axis
// where the centroids spread widest. Cheap to build; the baseline the SAH
// builders are measured against.
#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class ObjectMedianBuilder {
 public:
  // Uses max_leaf_size (a node with more triangles is split) and max_depth.
  explicit ObjectMedianBuilder(const BuildOptions& options) : options_(options) {}
  Bvh2 build(const TriangleMesh& mesh) const;

 private:
  BuildOptions options_;
};

}  // namespace rtaccel::bvh
