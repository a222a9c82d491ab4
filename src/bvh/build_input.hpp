// What the top-down builders work on: one entry per valid triangle.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::bvh {

// 32 bytes, two to a cache line: the top-down builders pass over the whole
// array twice per tree level (binning, then partitioning), so its size is
// their memory traffic. The centroid is computed from the box, not stored.
struct BuildPrimitive {
  Aabb bounds;
  float zero = 0.0f;              // after bounds.max: a SIMD load of max reads a harmless fourth lane
  std::uint32_t triangle_id = 0;  // index in the mesh (or of the box, for a tree over boxes)

  // The centre of bounds, halved before adding so that boxes near the float
  // range do not overflow.
  Vec3f centroid() const { return bounds.min * 0.5f + bounds.max * 0.5f; }
};
static_assert(sizeof(BuildPrimitive) == 32);

// The valid triangles of the mesh (TriangleMesh::validate), in mesh order.
std::vector<BuildPrimitive> make_build_primitives(const TriangleMesh& mesh);
// The boxes that are neither empty nor non-finite, in order, each with its
// index as triangle_id.
std::vector<BuildPrimitive> make_build_primitives(std::span<const Aabb> boxes);

}  // namespace rtaccel::bvh
