// The wide tree's SAH cost and shape, from a walk over a finished tree.
#include <algorithm>

#include "wide_shape.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"

namespace rtaccel::bvh {

namespace {

template <int Width>
double sah_cost_of(const WideBvh<Width>& bvh, std::uint32_t ref, const Aabb& bounds, float traversal_cost,
                   float triangle_cost) {
  const double area = bounds.half_area();
  // A leaf costs its packs' lanes, full or not: each pack is one test of
  // kPackWidth triangles, as the builder's pack-costed SAH counts them.
  if (ChildRef::is_leaf(ref)) return area * triangle_cost * double(ChildRef::pack_count(ref) * kPackWidth);
  const WideNode<Width>& node = bvh.node(ref);
  double cost = area * traversal_cost;
  for (int slot = 0; slot < Width; ++slot) {
    const Aabb child = node.child_bounds(slot);
    if (child.is_empty()) continue;
    cost += sah_cost_of(bvh, node.child[slot], child, traversal_cost, triangle_cost);
  }
  return cost;
}

}  // namespace

template <int Width>
WideShape measure_wide_shape(const WideBvh<Width>& bvh, float traversal_cost, float triangle_cost) {
  WideShape shape;
  for (std::uint32_t node_block : bvh.node_blocks) {
    const WideNode<Width>& node = bvh.node(node_block);
    for (int slot = 0; slot < Width; ++slot) {
      if (!ChildRef::is_leaf(node.child[slot]) || node.child_bounds(slot).is_empty()) continue;
      const std::size_t triangles = bvh.leaf_triangles(node.child[slot]);
      ++shape.leaves;
      shape.leaf_triangles += triangles;
      shape.max_leaf_triangles = std::max(shape.max_leaf_triangles, triangles);
    }
  }
  shape.sah_cost = wide_sah_cost(bvh, traversal_cost, triangle_cost);
  return shape;
}

template <int Width>
double wide_sah_cost(const WideBvh<Width>& bvh, float traversal_cost, float triangle_cost) {
  if (bvh.empty()) return 0.0;
  const Aabb root = bvh.bounds();
  const double root_area = root.half_area();
  if (!(root_area > 0)) return 0.0;
  return sah_cost_of(bvh, 0, root, traversal_cost, triangle_cost) / root_area;
}

template WideShape measure_wide_shape<4>(const WideBvh<4>&, float, float);
template WideShape measure_wide_shape<8>(const WideBvh<8>&, float, float);
template double wide_sah_cost<4>(const WideBvh<4>&, float, float);
template double wide_sah_cost<8>(const WideBvh<8>&, float, float);

}  // namespace rtaccel::bvh
