// A uniform grid over the scene box, traversed cell by cell with the 3D-DDA
// of Amanatides and Woo 1987, "A fast voxel traversal algorithm for ray
// tracing". Each triangle is referenced from every cell it overlaps.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/traverse.hpp"  // NoTraversalCounters, TraversalCounters
#include "rtaccel/hit_filter.hpp"
#include "rtaccel/ray_box.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel::grid {

using bvh::NoTraversalCounters;
using bvh::TraversalCounters;

struct UniformGrid {
  Aabb bounds;
  std::array<int, 3> cells_per_axis{0, 0, 0};
  Vec3f cell_size;
  // Cell (x, y, z) is cell x + nx * (y + ny * z); its triangles are
  // references[cell_offsets[cell] .. cell_offsets[cell + 1]), indices into triangles.
  std::vector<std::uint32_t> cell_offsets;
  std::vector<std::uint32_t> references;
  std::vector<TriangleVertices> triangles;  // the valid triangles, in mesh order
  std::vector<std::uint32_t> triangle_ids;     // -> triangle index in the mesh

  std::size_t cell_count() const {
    return std::size_t(cells_per_axis[0]) * std::size_t(cells_per_axis[1]) * std::size_t(cells_per_axis[2]);
  }

  template <class Test = WatertightTest, class Counters = NoTraversalCounters, class Filter = AcceptEveryHit>
  Hit intersect(const Ray& input, Counters&& counters = {}, const Filter& filter = {}) const {
    const TraceableRay traced(input);
    const Ray& ray = traced.ray;
    Hit hit;
    const typename Test::RayData test_ray(ray);
    walk_cells(ray, counters, [&](std::uint32_t begin, std::uint32_t end, float& tmax) {
      TriangleHit candidate;
      for (std::uint32_t r = begin; r < end; ++r) {
        const std::uint32_t i = references[r];
        if (Test::intersect(triangles[i], test_ray, ray.tmin, tmax, candidate) &&
            is_preferred_hit(candidate.t, triangle_ids[i], tmax, hit.prim) &&
            filter_accepts(filter, candidate.t, traced.t_scale, triangle_ids[i], candidate.u, candidate.v)) {
          tmax = candidate.t;
          hit = {candidate.t, triangle_ids[i], candidate.u, candidate.v};
        }
      }
      return false;  // keep walking; walk_cells stops once tmax is inside the cell
    });
    hit.t = traced.to_caller_t(hit.t);
    return hit;
  }

  template <class Test = WatertightTest, class Counters = NoTraversalCounters, class Filter = AcceptEveryHit>
  bool occluded(const Ray& input, Counters&& counters = {}, const Filter& filter = {}) const {
    const TraceableRay traced(input);
    const Ray& ray = traced.ray;
    bool found = false;
    const typename Test::RayData test_ray(ray);
    walk_cells(ray, counters, [&](std::uint32_t begin, std::uint32_t end, float& tmax) {
      TriangleHit candidate;
      for (std::uint32_t r = begin; r < end; ++r) {
        const std::uint32_t i = references[r];
        if (Test::intersect(triangles[i], test_ray, ray.tmin, tmax, candidate) &&
            filter_accepts(filter, candidate.t, traced.t_scale, triangle_ids[i], candidate.u, candidate.v))
          return found = true;
      }
      return false;
    });
    return found;
  }

  // The walk locates its first cell from the entry point org + t * dir,
  // which carries a rounding error of a few ulps of the coordinates' size,
  // and orders its steps by distances of the same precision. Where that
  // error reaches half a cell (an origin at 1e16 and cells of 1e-22: found
  // by fuzz_build_trace) the walk visits the wrong cells; such rays test
  // every reference instead. Axes of one cell never step and do not count.
  bool dda_is_exact_enough(const Ray& ray) const {
    const float rounding =
        (max_abs_component(ray.org) + max_abs_component(bounds.min) + max_abs_component(bounds.max)) * 0x1p-22f;
    for (int axis = 0; axis < 3; ++axis)
      if (cells_per_axis[axis] > 1 && !(rounding <= cell_size[axis] * 0.5f)) return false;
    return true;
  }

  // Visits the cells the ray crosses in order. `visit(begin, end, tmax)` tests a cell's references and may lower tmax to a hit
  // distance; it returns true to stop. The walk also stops when tmax lies
  // within the cell just visited: a hit found there (even one on a triangle
  // that extends into later cells) is closer than anything later cells hold.
  template <class Counters, class CellVisitor>
  void walk_cells(const Ray& ray, Counters& counters, CellVisitor&& visit) const {
    if (triangles.empty() || is_degenerate_ray(ray)) return;
    const BoxTestRay box_ray(ray);
    float tmax = ray.tmax;
    float t_entry = 0;
    if (!intersect_box(bounds.min, bounds.max, box_ray, ray.tmin, tmax, t_entry)) return;
    if (!dda_is_exact_enough(ray)) {
      // Every reference as one visit: slow but right, and only for such rays.
      counters.test_triangles(static_cast<std::uint32_t>(references.size()));
      visit(std::uint32_t{0}, static_cast<std::uint32_t>(references.size()), tmax);
      return;
    }

    int cell[3], step[3], end_cell[3];
    float t_next[3], t_delta[3];
    const Vec3f entry_point = ray.org + ray.dir * t_entry;
    for (int axis = 0; axis < 3; ++axis) {
      const int n = cells_per_axis[axis];
      const float offset = (entry_point[axis] - bounds.min[axis]) / cell_size[axis];
      // The entry point lies on or in the box up to rounding; clamp into it.
      // (clamped as a float first: converting a float beyond int's range is undefined)
      cell[axis] = static_cast<int>(std::isfinite(offset) ? std::clamp(offset, 0.0f, float(n - 1)) : 0.0f);
      if (ray.dir[axis] > 0.0f) {
        step[axis] = 1;
        end_cell[axis] = n;
        t_next[axis] = (bounds.min[axis] + float(cell[axis] + 1) * cell_size[axis] - ray.org[axis]) / ray.dir[axis];
        t_delta[axis] = cell_size[axis] / ray.dir[axis];
      } else if (ray.dir[axis] < 0.0f) {
        step[axis] = -1;
        end_cell[axis] = -1;
        t_next[axis] = (bounds.min[axis] + float(cell[axis]) * cell_size[axis] - ray.org[axis]) / ray.dir[axis];
        t_delta[axis] = -cell_size[axis] / ray.dir[axis];
      } else {
        step[axis] = 0;
        end_cell[axis] = -2;  // never reached
        t_next[axis] = std::numeric_limits<float>::infinity();
        t_delta[axis] = std::numeric_limits<float>::infinity();
      }
    }

    const std::size_t nx = std::size_t(cells_per_axis[0]), nxy = nx * std::size_t(cells_per_axis[1]);
    for (;;) {
      const int exit_axis = (t_next[0] < t_next[1]) ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
      const float cell_exit = t_next[exit_axis];
      const std::size_t index = std::size_t(cell[0]) + nx * std::size_t(cell[1]) + nxy * std::size_t(cell[2]);
      const std::uint32_t begin = cell_offsets[index], end = cell_offsets[index + 1];
      counters.visit_node();
      if (begin != end) {
        counters.test_triangles(end - begin);
        if (visit(begin, end, tmax)) return;
      }
      // Covers both a hit inside this cell and the ray's own end. Where
      // rounding puts a hit just past cell_exit, the walk simply goes on one
      // more cell; the reverse error is covered by inserting triangles into
      // slightly enlarged cells (see the builder). A hit exactly at the exit
      // goes on too: the next cell may hold a tie with a lower triangle
      // index, which is the one naive returns.
      if (tmax < cell_exit) return;
      cell[exit_axis] += step[exit_axis];
      if (cell[exit_axis] == end_cell[exit_axis]) return;
      t_next[exit_axis] += t_delta[exit_axis];
    }
  }
};

// Cells per axis for a box and triangle count: cubic cells of a size that
// gives about `lambda * triangles` cells in all (Cleary and Wyvill 1988),
// with flat axes given one cell, and at most `max_cells` cells.
std::array<int, 3> choose_resolution(const Aabb& bounds, std::size_t triangles, float lambda, std::size_t max_cells);

UniformGrid build_uniform_grid(const TriangleMesh& mesh, const BuildOptions& options);

}  // namespace rtaccel::grid
