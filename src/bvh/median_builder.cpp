#include "rtaccel/bvh/median_builder.hpp"

#include <algorithm>

#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

// Halves the node by centroid on the axis of widest centroid spread. The
// reordering (nth_element) is serial within a node, so the tree is the same
// for every thread count; subtrees are built concurrently by the skeleton.
class MedianSplitPolicy {
 public:
  explicit MedianSplitPolicy(std::size_t max_leaf_size) : max_leaf_size_(max_leaf_size) {}

  std::optional<NodeSplit> operator()(std::span<BuildPrimitive> primitives, const NodeBounds& node,
                                      bool parallel) const {
    if (primitives.size() <= max_leaf_size_) return std::nullopt;
    // The axis of largest centroid extent, not depth % 3: on elongated
    // scenes cycling axes makes slivers.
    const int axis = node.centroids.largest_axis();
    const std::size_t middle = primitives.size() / 2;
    std::nth_element(primitives.begin(), primitives.begin() + std::ptrdiff_t(middle), primitives.end(),
                     [axis](const BuildPrimitive& a, const BuildPrimitive& b) {
                       return a.centroid()[axis] < b.centroid()[axis];
                     });
    return split_at(primitives, middle, parallel);
  }

 private:
  std::size_t max_leaf_size_;
};

}  // namespace

Bvh2 ObjectMedianBuilder::build(const TriangleMesh& mesh) const {
  return build_top_down(mesh, options_.max_depth, options_.threads, MedianSplitPolicy(options_.max_leaf_size));
}

}  // namespace rtaccel::bvh
