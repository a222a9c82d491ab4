// TriangleMesh: positions plus index triples, and the validation that decides
// which triangles can ever be hit.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rtaccel/geometry.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel {

// Why a triangle can never be hit. A flagged triangle keeps its index (hit
// indices always refer to the mesh's own order); the structures skip it.
enum class TriangleFlag : std::uint8_t {
  valid = 0,
  index_out_of_range = 1,  // a vertex index >= positions.size()
  non_finite = 2,          // a vertex coordinate is NaN or infinite
  degenerate = 3,          // zero area: its vertices are collinear or repeated
};

const char* to_string(TriangleFlag flag);

struct MeshValidation {
  std::size_t triangles = 0;
  std::size_t valid = 0;
  std::size_t index_out_of_range = 0;
  std::size_t non_finite = 0;
  std::size_t degenerate = 0;
  std::vector<TriangleFlag> flags;  // one per triangle

  std::size_t flagged() const { return triangles - valid; }
};

struct TriangleMesh {
  std::vector<Vec3f> positions;
  std::vector<std::array<std::uint32_t, 3>> indices;

  std::size_t triangle_count() const { return indices.size(); }
  // The corners of triangle i; its indices must be in range.
  TriangleVertices vertices(std::size_t i) const {
    return {positions[indices[i][0]], positions[indices[i][1]], positions[indices[i][2]]};
  }

  // Classifies every triangle. A triangle is degenerate when the cross
  // product of its edges is exactly zero: such a triangle has no plane, and
  // no ray test can report a meaningful hit on it.
  MeshValidation validate() const;
  // The flag validate() gives triangle i, without allocating.
  TriangleFlag classify(std::size_t i) const;
  // validate().valid, without allocating (refits call it every frame).
  std::size_t count_valid() const;

  // Box over the vertices of the valid triangles (empty box if there are none).
  Aabb bounds() const;
};

}  // namespace rtaccel
