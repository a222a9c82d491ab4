// A BVH2 over boxes (the instance level of a scene), in the node layout of
// rtaccel/bvh/node.hpp, so that the same traversal serves it. Instances are
// few, so an object-median split is enough.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/bvh/node.hpp"

namespace rtaccel::embree3 {

// Returns the nodes (empty when there are no boxes) and fills `leaf_order`
// with the box indices in leaf order. Empty or non-finite boxes are left out.
std::vector<bvh::Bvh2Node> build_box_bvh(std::span<const Aabb> boxes, std::vector<std::uint32_t>& leaf_order);

}  // namespace rtaccel::embree3
