#include "bvh2_accelerator.hpp"

#include <cstdint>
#include <vector>

#include "../structure_accelerator.hpp"

namespace rtaccel::bvh {

namespace {

// A binary tree of any builder but the spatial-split one is refitted in place.
struct Bvh2Tracer : detail::InlineTracer<Bvh2> {
  bool refittable = false;  // every leaf holds whole triangles, each once

  bool can_refit() const { return refittable; }
  template <class Visit>
  void for_each_triangle_id(Visit&& visit) const {
    for (const std::uint32_t id : structure.triangle_ids) visit(id);
  }
  void refit(const TriangleMesh& mesh, unsigned threads) { bvh::refit(structure, mesh, threads); }
  double sah_cost(float traversal_cost, float triangle_cost) const {
    return measure_shape(structure, traversal_cost, triangle_cost).sah_cost;
  }
};

}  // namespace

std::unique_ptr<Accelerator> make_bvh2_accelerator(std::string name, Bvh2 bvh, const TriangleMesh& mesh,
                                                   const BuildOptions& options, double build_ms, bool refittable) {
  const Bvh2Shape shape = measure_shape(bvh, options.sah_traversal_cost, options.sah_triangle_cost);
  AccelStats stats;
  stats.accel = std::move(name);
  stats.triangles = mesh.triangle_count();
  // A spatial-split tree holds some triangles in several leaves: count each
  // triangle once, and the leaf entries as references.
  std::vector<std::uint8_t> held(mesh.triangle_count(), 0);
  std::size_t distinct = 0;
  for (const std::uint32_t id : bvh.triangle_ids) {
    distinct += held[id] == 0 ? 1 : 0;
    held[id] = 1;
  }
  stats.valid_triangles = distinct;
  stats.references_per_triangle = distinct == 0 ? 0.0 : double(bvh.triangle_ids.size()) / double(distinct);
  stats.nodes = shape.nodes;
  stats.leaves = shape.leaves;
  stats.max_depth = shape.max_depth;
  stats.mean_leaf_triangles = shape.mean_leaf_triangles;
  stats.max_leaf_triangles = shape.max_leaf_triangles;
  stats.bytes_per_node = sizeof(Bvh2Node);
  stats.node_bytes = bvh.nodes.size() * sizeof(Bvh2Node);
  stats.index_bytes = bvh.triangle_ids.size() * sizeof(std::uint32_t);
  stats.triangle_bytes = bvh.triangles.size() * sizeof(TriangleVertices);
  stats.sah_cost = shape.sah_cost;
  stats.sah_traversal_cost = options.sah_traversal_cost;
  stats.sah_triangle_cost = options.sah_triangle_cost;
  stats.build_ms = build_ms;
  Bvh2Tracer tracer{{std::move(bvh)}};
  tracer.refittable = refittable && tracer.structure.triangle_ids.size() == distinct;
  return std::make_unique<detail::StructureAccelerator<Bvh2Tracer>>(std::move(tracer), options, std::move(stats));
}

}  // namespace rtaccel::bvh
