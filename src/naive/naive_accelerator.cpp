#include "naive_accelerator.hpp"

#include <chrono>

#include "../structure_accelerator.hpp"
#include "rtaccel/naive/naive.hpp"

namespace rtaccel::naive {

TriangleList TriangleList::build(const TriangleMesh& mesh) {
  const MeshValidation validation = mesh.validate();
  TriangleList list;
  list.triangles.reserve(validation.valid);
  list.triangle_ids.reserve(validation.valid);
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
    if (validation.flags[i] != TriangleFlag::valid) continue;
    list.triangles.push_back(mesh.vertices(i));
    list.triangle_ids.push_back(static_cast<std::uint32_t>(i));
  }
  return list;
}

std::unique_ptr<Accelerator> make_naive_accelerator(const TriangleMesh& mesh, const BuildOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  TriangleList list = TriangleList::build(mesh);
  AccelStats stats;
  stats.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  stats.accel = "naive";
  stats.triangles = mesh.triangle_count();
  stats.valid_triangles = list.triangles.size();
  stats.triangle_bytes = list.triangles.size() * sizeof(TriangleVertices);
  stats.index_bytes = list.triangle_ids.size() * sizeof(std::uint32_t);
  return std::make_unique<detail::StructureAccelerator<TriangleList>>(std::move(list), options, std::move(stats));
}

}  // namespace rtaccel::naive
