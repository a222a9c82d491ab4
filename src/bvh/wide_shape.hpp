// What the statistics of a wide BVH need from its tree, gathered while the
// collapse writes it (a built tree) or by a walk over it (a loaded one).
#pragma once

#include <cstddef>

#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"

namespace rtaccel::bvh {

struct WideShape {
  std::size_t leaves = 0, leaf_triangles = 0, max_leaf_triangles = 0;
  double sah_cost = 0;  // wide_sah_cost with the given constants, to the bit
};

// collapse_to_wide, with the tree's shape gathered on the way, on up to
// `threads` threads (as BuildOptions::threads). mesh: where the leaves'
// corners are read when `binary` holds their ids only (LeafData::ids_only),
// for vertex packs and for the boxes of slices of oversized leaves; null
// when binary has them (otherwise std::invalid_argument).
template <int Width>
WideBvh<Width> collapse_to_wide(const Bvh2& binary, WideLeaves leaves, float traversal_cost, float triangle_cost,
                                WideShape& shape, unsigned threads = 1, const TriangleMesh* mesh = nullptr);
// The same shape from a walk over a finished tree.
template <int Width>
WideShape measure_wide_shape(const WideBvh<Width>& bvh, float traversal_cost, float triangle_cost);

}  // namespace rtaccel::bvh
