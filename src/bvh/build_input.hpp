// What the top-down builders work on: one entry per valid triangle.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::bvh {

struct BuildPrimitive {
  Aabb bounds;
  Vec3f centroid;            // centre of bounds
  std::uint32_t triangle_id;  // index in the mesh (or of the box, for a tree over boxes)
};

// The valid triangles of the mesh (TriangleMesh::validate), in mesh order.
std::vector<BuildPrimitive> make_build_primitives(const TriangleMesh& mesh);
// The boxes that are neither empty nor non-finite, in order, each with its
// index as triangle_id.
std::vector<BuildPrimitive> make_build_primitives(std::span<const Aabb> boxes);

// Fills bvh.triangles and bvh.triangle_ids from the builder's final primitive
// order, which is the leaf order.
void store_leaf_triangles(const TriangleMesh& mesh, std::span<const BuildPrimitive> leaf_order, Bvh2& bvh);

}  // namespace rtaccel::bvh
