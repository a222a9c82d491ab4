#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "rtaccel/grid/triangle_box_overlap.hpp"
#include "rtaccel/grid/uniform_grid.hpp"
#include "rtaccel/naive/naive.hpp"

namespace rtaccel::grid {

namespace {

// Cells are enlarged by this fraction of their size when triangles are
// inserted, so that rounding in the DDA's cell arithmetic (which is far
// smaller) can never step past a cell that a triangle touches.
constexpr float kInsertionMargin = 1e-3f;

struct CellRange {
  int lo[3], hi[3];
};

class GridInserter {
 public:
  explicit GridInserter(const UniformGrid& grid) : grid_(grid) {
    for (int axis = 0; axis < 3; ++axis) inverse_cell_size_[axis] = 1.0f / grid.cell_size[axis];
    half_cell_ = grid.cell_size * (0.5f * (1.0f + 2.0f * kInsertionMargin));
  }

  // Calls emit(cell_index) for every cell the (enlarged-cell) test says the
  // triangle overlaps, in increasing cell order.
  template <class Emit>
  void for_each_cell(const TriangleVertices& tri, Emit&& emit) const {
    const Vec3f a = tri.v0, b = tri.v1, c = tri.v2;
    const CellRange range = cell_range(a, b, c);
    const bool single_cell = range.lo[0] == range.hi[0] && range.lo[1] == range.hi[1] && range.lo[2] == range.hi[2];
    const std::size_t nx = std::size_t(grid_.cells_per_axis[0]);
    const std::size_t nxy = nx * std::size_t(grid_.cells_per_axis[1]);
    for (int z = range.lo[2]; z <= range.hi[2]; ++z)
      for (int y = range.lo[1]; y <= range.hi[1]; ++y)
        for (int x = range.lo[0]; x <= range.hi[0]; ++x) {
          if (!single_cell) {
            const Vec3f center = grid_.bounds.min + grid_.cell_size * Vec3f(float(x) + 0.5f, float(y) + 0.5f, float(z) + 0.5f);
            if (!triangle_overlaps_box(a, b, c, center, half_cell_)) continue;
          }
          emit(std::size_t(x) + nx * std::size_t(y) + nxy * std::size_t(z));
        }
  }

  // The cells for_each_cell tests for the triangle: its box's cell range.
  std::size_t candidate_cells(const TriangleVertices& tri) const {
    const CellRange range = cell_range(tri.v0, tri.v1, tri.v2);
    std::size_t cells = 1;
    for (int axis = 0; axis < 3; ++axis) cells *= std::size_t(range.hi[axis] - range.lo[axis] + 1);
    return cells;
  }

 private:
  CellRange cell_range(Vec3f a, Vec3f b, Vec3f c) const {
    CellRange range{};
    for (int axis = 0; axis < 3; ++axis) {
      const float lo = std::min({a[axis], b[axis], c[axis]}) - grid_.bounds.min[axis];
      const float hi = std::max({a[axis], b[axis], c[axis]}) - grid_.bounds.min[axis];
      const int last = grid_.cells_per_axis[axis] - 1;
      range.lo[axis] = cell_of(lo * inverse_cell_size_[axis] - kInsertionMargin, last);
      range.hi[axis] = cell_of(hi * inverse_cell_size_[axis] + kInsertionMargin, last);
    }
    return range;
  }

  // floor(x) clamped to [0, last], converted only once in range (NaN -> 0).
  static int cell_of(float x, int last) {
    const float f = std::floor(x);
    return f >= float(last) ? last : f > 0.0f ? int(f) : 0;
  }

  const UniformGrid& grid_;
  Vec3f inverse_cell_size_;
  Vec3f half_cell_;
};

Aabb padded_bounds(const Aabb& bounds) {
  // A margin keeps flat scenes (all triangles in one axis plane) from giving
  // zero-size cells, and keeps every triangle strictly inside the grid box.
  const Vec3f extent = bounds.extent();
  const float largest = std::max({extent.x, extent.y, extent.z});
  const float margin = largest > 0.0f ? largest * 1e-4f : 1.0f;
  // Clamped, so a scene reaching FLT_MAX keeps a finite box.
  constexpr float kMax = std::numeric_limits<float>::max();
  return {rtaccel::max(bounds.min - Vec3f(margin), Vec3f(-kMax)), rtaccel::min(bounds.max + Vec3f(margin), Vec3f(kMax))};
}

}  // namespace

std::array<int, 3> choose_resolution(const Aabb& bounds, std::size_t triangles, float lambda, std::size_t max_cells) {
  const Vec3f extent = bounds.extent();
  const float largest = std::max({extent.x, extent.y, extent.z});
  std::array<int, 3> cells{1, 1, 1};
  // A box wider than FLT_MAX has no finite cell size: one cell.
  if (triangles == 0 || !(largest > 0.0f) || !std::isfinite(largest)) return cells;
  // Axes much thinner than the largest one are treated as flat: one cell.
  double volume = 1.0;
  int dimensions = 0;
  for (int axis = 0; axis < 3; ++axis)
    if (extent[axis] > largest * 1e-3f) {
      volume *= extent[axis];
      ++dimensions;
    }
  const double target_cells =
      std::clamp(double(lambda) * double(triangles), 1.0, double(std::max<std::size_t>(max_cells, 1)));
  double cell_edge = std::pow(volume / target_cells, 1.0 / dimensions);
  for (;;) {
    std::size_t total = 1;
    for (int axis = 0; axis < 3; ++axis) {
      cells[axis] = extent[axis] > largest * 1e-3f
                        ? int(std::clamp(std::round(extent[axis] / cell_edge), 1.0, double(1 << 16)))
                        : 1;
      total *= std::size_t(cells[axis]);
    }
    if (total <= std::max<std::size_t>(max_cells, 1)) return cells;
    cell_edge *= 1.05;  // rounding overshot the cap: coarsen a little
  }
}

UniformGrid build_uniform_grid(const TriangleMesh& mesh, const BuildOptions& options) {
  UniformGrid grid;
  naive::TriangleList valid = naive::TriangleList::build(mesh);
  grid.triangles = std::move(valid.triangles);
  grid.triangle_ids = std::move(valid.triangle_ids);
  // Bounds of the valid triangles, from the list just gathered (mesh.bounds()
  // would validate the mesh a second time).
  Aabb triangle_bounds;
  for (const TriangleVertices& tri : grid.triangles) {
    triangle_bounds.extend(tri.v0);
    triangle_bounds.extend(tri.v1);
    triangle_bounds.extend(tri.v2);
  }
  grid.bounds = padded_bounds(triangle_bounds);
  const std::size_t triangle_count = grid.triangles.size();
  if (triangle_count == 0) {
    grid.cells_per_axis = {1, 1, 1};
    grid.cell_size = grid.bounds.extent();
    grid.cell_offsets = {0, 0};
    return grid;
  }

  tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : int(options.threads));
  // Memory bound: large triangles in a fine grid can need far more references
  // than triangles. Past this budget the grid is coarsened and rebuilt.
  const std::size_t reference_budget = std::clamp<std::size_t>(32 * triangle_count, 1u << 24, 0x7FFFFFFFu);
  // Time bound: counting the references runs one triangle-box test per cell
  // of each triangle's cell range, which for large triangles in a fine grid
  // (100,000 copies of one big triangle; a million triangles within 1e-6 of
  // one point, where a fine grid puts each in millions of cells) is far more
  // work than the references themselves. The ranges are summed first, in
  // O(triangles), and a grid needing more tests than the reference budget
  // is coarsened untested.
  const std::size_t test_budget = reference_budget;
  std::size_t max_cells = options.grid_max_cells;
  std::vector<std::uint32_t> references_per_triangle(triangle_count);
  std::vector<std::size_t> first_reference(triangle_count + 1);
  for (;;) {
    grid.cells_per_axis = choose_resolution(grid.bounds, triangle_count, options.grid_lambda, max_cells);
    const Vec3f extent = grid.bounds.extent();
    grid.cell_size = {extent.x / float(grid.cells_per_axis[0]), extent.y / float(grid.cells_per_axis[1]),
                      extent.z / float(grid.cells_per_axis[2])};
    const GridInserter inserter(grid);
    if (grid.cell_count() > 1) {
      std::size_t tests = 0;
      for (std::size_t i = 0; i < triangle_count && tests <= test_budget; ++i)
        tests += inserter.candidate_cells(grid.triangles[i]);
      if (tests > test_budget) {
        max_cells = std::max<std::size_t>(1, grid.cell_count() / 4);
        continue;
      }
    }
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, triangle_count, [&](std::size_t i) {
        std::uint32_t count = 0;
        inserter.for_each_cell(grid.triangles[i], [&](std::size_t) { ++count; });
        references_per_triangle[i] = count;
      });
    });
    first_reference[0] = 0;
    for (std::size_t i = 0; i < triangle_count; ++i)
      first_reference[i + 1] = first_reference[i] + references_per_triangle[i];
    if (first_reference[triangle_count] <= reference_budget || grid.cell_count() == 1) break;
    max_cells = std::max<std::size_t>(1, grid.cell_count() / 4);
  }

  // Fill (cell, triangle) pairs in triangle order, then a stable counting sort
  // by cell: each cell lists its triangles in mesh order whatever the thread
  // count, so ties between equal distances resolve the same way every run.
  const GridInserter inserter(grid);
  const std::size_t reference_count = first_reference[triangle_count];
  std::vector<std::uint32_t> reference_cells(reference_count);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, triangle_count, [&](std::size_t i) {
      std::size_t slot = first_reference[i];
      inserter.for_each_cell(grid.triangles[i],
                             [&](std::size_t cell) { reference_cells[slot++] = static_cast<std::uint32_t>(cell); });
    });
  });
  grid.cell_offsets.assign(grid.cell_count() + 1, 0);
  for (std::uint32_t cell : reference_cells) ++grid.cell_offsets[cell + 1];
  for (std::size_t cell = 0; cell < grid.cell_count(); ++cell) grid.cell_offsets[cell + 1] += grid.cell_offsets[cell];
  grid.references.resize(reference_count);
  std::vector<std::uint32_t> cursor(grid.cell_offsets.begin(), grid.cell_offsets.end() - 1);
  for (std::size_t i = 0; i < triangle_count; ++i)
    for (std::size_t r = first_reference[i]; r < first_reference[i + 1]; ++r)
      grid.references[cursor[reference_cells[r]]++] = static_cast<std::uint32_t>(i);
  return grid;
}

}  // namespace rtaccel::grid
