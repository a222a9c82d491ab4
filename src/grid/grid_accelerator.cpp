#include "grid_accelerator.hpp"

#include <chrono>

#include "../batch.hpp"

namespace rtaccel::grid {

GridAccelerator::GridAccelerator(const TriangleMesh& mesh, const BuildOptions& options) : threads_(options.threads) {
  const auto start = std::chrono::steady_clock::now();
  grid_ = build_uniform_grid(mesh, options);
  stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  stats_.accel = "grid";
  stats_.triangles = mesh.triangle_count();
  stats_.valid_triangles = grid_.triangles.size();
  stats_.cells_per_axis = grid_.cells_per_axis;
  stats_.nodes = grid_.cell_count();
  std::size_t empty = 0, largest = 0;
  for (std::size_t cell = 0; cell < grid_.cell_count(); ++cell) {
    const std::size_t count = grid_.cell_offsets[cell + 1] - grid_.cell_offsets[cell];
    empty += count == 0;
    largest = std::max(largest, count);
  }
  stats_.leaves = grid_.cell_count() - empty;
  stats_.empty_cell_fraction = grid_.cell_count() ? double(empty) / double(grid_.cell_count()) : 0.0;
  stats_.max_leaf_triangles = largest;
  stats_.mean_leaf_triangles = stats_.leaves ? double(grid_.references.size()) / double(stats_.leaves) : 0.0;
  stats_.references_per_triangle =
      grid_.triangles.empty() ? 0.0 : double(grid_.references.size()) / double(grid_.triangles.size());
  stats_.bytes_per_node = sizeof(std::uint32_t);
  stats_.node_bytes = grid_.cell_offsets.size() * sizeof(std::uint32_t);
  stats_.index_bytes = (grid_.references.size() + grid_.triangle_ids.size()) * sizeof(std::uint32_t);
  stats_.triangle_bytes = grid_.triangles.size() * sizeof(PrecomputedTriangle);
}

void GridAccelerator::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
  detail::intersect_batch(grid_, threads_, rays, hits);
}

void GridAccelerator::occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
  detail::occluded_batch(grid_, threads_, rays, occluded);
}

void GridAccelerator::intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const {
  detail::intersect_counting_batch(grid_, threads_, rays, hits, costs);
}

}  // namespace rtaccel::grid
