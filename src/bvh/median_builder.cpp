#include "rtaccel/bvh/median_builder.hpp"

#include <algorithm>

#include "rtaccel/bvh/top_down_builder.hpp"

namespace rtaccel::bvh {

Bvh2 ObjectMedianBuilder::build(const TriangleMesh& mesh) const {
  const std::size_t max_leaf_size = options_.max_leaf_size;
  return build_top_down(mesh, options_.max_depth,
                        [max_leaf_size](std::span<BuildPrimitive> primitives, const Aabb&) -> std::optional<std::size_t> {
                          if (primitives.size() <= max_leaf_size) return std::nullopt;
                          // The axis of largest centroid extent, not depth % 3: on
                          // elongated scenes cycling axes makes slivers.
                          const int axis = centroid_bounds(primitives).largest_axis();
                          const std::size_t middle = primitives.size() / 2;
                          std::nth_element(primitives.begin(), primitives.begin() + middle, primitives.end(),
                                           [axis](const BuildPrimitive& a, const BuildPrimitive& b) {
                                             return a.centroid[axis] < b.centroid[axis];
                                           });
                          return middle;
                        });
}

}  // namespace rtaccel::bvh
