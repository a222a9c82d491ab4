#include "grid_accelerator.hpp"

#include <algorithm>
#include <chrono>

#include "../structure_accelerator.hpp"
#include "rtaccel/grid/uniform_grid.hpp"

namespace rtaccel::grid {

std::unique_ptr<Accelerator> make_grid_accelerator(const TriangleMesh& mesh, const BuildOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  UniformGrid grid = build_uniform_grid(mesh, options);
  AccelStats stats;
  stats.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  stats.accel = "grid";
  stats.triangles = mesh.triangle_count();
  stats.valid_triangles = grid.triangles.size();
  stats.cells_per_axis = grid.cells_per_axis;
  stats.nodes = grid.cell_count();
  std::size_t empty = 0, largest = 0;
  for (std::size_t cell = 0; cell < grid.cell_count(); ++cell) {
    const std::size_t count = grid.cell_offsets[cell + 1] - grid.cell_offsets[cell];
    empty += count == 0;
    largest = std::max(largest, count);
  }
  stats.leaves = grid.cell_count() - empty;
  stats.empty_cell_fraction = grid.cell_count() ? double(empty) / double(grid.cell_count()) : 0.0;
  stats.max_leaf_triangles = largest;
  stats.mean_leaf_triangles = stats.leaves ? double(grid.references.size()) / double(stats.leaves) : 0.0;
  stats.references_per_triangle =
      grid.triangles.empty() ? 0.0 : double(grid.references.size()) / double(grid.triangles.size());
  stats.bytes_per_node = sizeof(std::uint32_t);
  stats.node_bytes = grid.cell_offsets.size() * sizeof(std::uint32_t);
  stats.index_bytes = (grid.references.size() + grid.triangle_ids.size()) * sizeof(std::uint32_t);
  stats.triangle_bytes = grid.triangles.size() * sizeof(TriangleVertices);
  return std::make_unique<detail::StructureAccelerator<detail::InlineTracer<UniformGrid>>>(
      detail::InlineTracer<UniformGrid>{std::move(grid)}, options, std::move(stats));
}

}  // namespace rtaccel::grid
