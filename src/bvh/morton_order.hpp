// Primitives sorted along a Morton curve (Morton 1966) of their centroids,
// on a 2^21 grid per axis over the centroids' box: the order MortonBuilder
// splits.
#pragma once

#include <cstdint>
#include <vector>

#include "build_input.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::bvh {

struct MortonOrder {
  std::vector<BuildPrimitive> primitives;  // the mesh's valid triangles, sorted by code
  std::vector<std::uint64_t> codes;        // codes[i]: primitives[i]'s 63-bit code
};

// Stable (equal codes keep the mesh's order), so the same for every thread
// count; threads as BuildOptions::threads.
MortonOrder sort_along_morton_curve(const TriangleMesh& mesh, unsigned threads);

}  // namespace rtaccel::bvh
