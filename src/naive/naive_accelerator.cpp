#include "naive_accelerator.hpp"

#include <chrono>

#include "../batch.hpp"

namespace rtaccel::naive {

TriangleList TriangleList::build(const TriangleMesh& mesh) {
  const MeshValidation validation = mesh.validate();
  TriangleList list;
  list.triangles.reserve(validation.valid);
  list.triangle_ids.reserve(validation.valid);
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
    if (validation.flags[i] != TriangleFlag::valid) continue;
    const auto& tri = mesh.indices[i];
    list.triangles.push_back(
        PrecomputedTriangle::from_vertices(mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]));
    list.triangle_ids.push_back(static_cast<std::uint32_t>(i));
  }
  return list;
}

NaiveAccelerator::NaiveAccelerator(const TriangleMesh& mesh, const BuildOptions& options)
    : threads_(options.threads) {
  const auto start = std::chrono::steady_clock::now();
  list_ = TriangleList::build(mesh);
  const auto stop = std::chrono::steady_clock::now();
  stats_.accel = "naive";
  stats_.triangles = mesh.triangle_count();
  stats_.valid_triangles = list_.triangles.size();
  stats_.triangle_bytes = list_.triangles.size() * sizeof(PrecomputedTriangle);
  stats_.index_bytes = list_.triangle_ids.size() * sizeof(std::uint32_t);
  stats_.build_ms = std::chrono::duration<double, std::milli>(stop - start).count();
}

void NaiveAccelerator::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
  detail::intersect_batch(list_, threads_, rays, hits);
}

void NaiveAccelerator::occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
  detail::occluded_batch(list_, threads_, rays, occluded);
}

void NaiveAccelerator::intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const {
  detail::intersect_counting_batch(list_, threads_, rays, hits, costs);
}

}  // namespace rtaccel::naive
