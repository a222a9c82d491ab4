// The binary BVH node: 32 bytes of plain data.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rtaccel/geometry.hpp"

namespace rtaccel::bvh {

// Nodes are stored depth-first with siblings adjacent: an inner node's two
// children are nodes[first_index] and nodes[first_index + 1], so one index
// serves both (the layout of madmann91/bvh v2). A leaf's triangles are
// triangles[first_index .. first_index + triangle_count) in leaf order.
struct Bvh2Node {
  Vec3f bounds_min;
  Vec3f bounds_max;
  std::uint32_t first_index = 0;
  std::uint32_t triangle_count = 0;  // 0 marks an inner node

  constexpr bool is_leaf() const { return triangle_count != 0; }
  // The box as {min.x, min.y, min.z, max.x, max.y, max.z}, for intersect_box.
  const float* bounds_data() const { return &bounds_min.x; }
  Aabb bounds() const { return {bounds_min, bounds_max}; }
};

static_assert(sizeof(Bvh2Node) == 32);
static_assert(offsetof(Bvh2Node, bounds_max) == 12, "bounds_data() relies on min and max being contiguous");

}  // namespace rtaccel::bvh
