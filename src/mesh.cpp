#include "rtaccel/mesh.hpp"

namespace rtaccel {

const char* to_string(TriangleFlag flag) {
  switch (flag) {
    case TriangleFlag::valid: return "valid";
    case TriangleFlag::index_out_of_range: return "index out of range";
    case TriangleFlag::non_finite: return "non-finite coordinate";
    case TriangleFlag::degenerate: return "degenerate (zero area)";
  }
  return "unknown";
}

namespace {
TriangleFlag classify_corners(const TriangleMesh& mesh, const std::array<std::uint32_t, 3>& tri) {
  const std::size_t vertex_count = mesh.positions.size();
  if (tri[0] >= vertex_count || tri[1] >= vertex_count || tri[2] >= vertex_count)
    return TriangleFlag::index_out_of_range;
  const Vec3f a = mesh.positions[tri[0]], b = mesh.positions[tri[1]], c = mesh.positions[tri[2]];
  if (!is_finite(a) || !is_finite(b) || !is_finite(c)) return TriangleFlag::non_finite;
  const Vec3f n = cross(b - a, c - a);
  if (n.x == 0.0f && n.y == 0.0f && n.z == 0.0f) return TriangleFlag::degenerate;
  // Edges so large that the normal overflows cannot be tested reliably either.
  if (!is_finite(n)) return TriangleFlag::non_finite;
  return TriangleFlag::valid;
}
}  // namespace

MeshValidation TriangleMesh::validate() const {
  MeshValidation result;
  result.triangles = indices.size();
  result.flags.resize(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const TriangleFlag flag = classify_corners(*this, indices[i]);
    result.flags[i] = flag;
    switch (flag) {
      case TriangleFlag::valid: ++result.valid; break;
      case TriangleFlag::index_out_of_range: ++result.index_out_of_range; break;
      case TriangleFlag::non_finite: ++result.non_finite; break;
      case TriangleFlag::degenerate: ++result.degenerate; break;
    }
  }
  return result;
}

TriangleFlag TriangleMesh::classify(std::size_t i) const { return classify_corners(*this, indices[i]); }

std::size_t TriangleMesh::count_valid() const {
  std::size_t valid = 0;
  for (const auto& tri : indices) valid += classify_corners(*this, tri) == TriangleFlag::valid ? 1 : 0;
  return valid;
}

Aabb TriangleMesh::bounds() const {
  Aabb box;
  const MeshValidation validation = validate();
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (validation.flags[i] != TriangleFlag::valid) continue;
    for (std::uint32_t vertex : indices[i]) box.extend(positions[vertex]);
  }
  return box;
}

}  // namespace rtaccel
