#include "bvh2_accelerator.hpp"

#include "../batch.hpp"

namespace rtaccel::bvh {

Bvh2Accelerator::Bvh2Accelerator(std::string name, Bvh2 bvh, const TriangleMesh& mesh, const BuildOptions& options,
                                 double build_ms)
    : bvh_(std::move(bvh)), threads_(options.threads) {
  const Bvh2Shape shape = measure_shape(bvh_, options.sah_traversal_cost, options.sah_triangle_cost);
  stats_.accel = std::move(name);
  stats_.triangles = mesh.triangle_count();
  stats_.valid_triangles = bvh_.triangles.size();
  stats_.nodes = shape.nodes;
  stats_.leaves = shape.leaves;
  stats_.max_depth = shape.max_depth;
  stats_.mean_leaf_triangles = shape.mean_leaf_triangles;
  stats_.max_leaf_triangles = shape.max_leaf_triangles;
  stats_.bytes_per_node = sizeof(Bvh2Node);
  stats_.node_bytes = bvh_.nodes.size() * sizeof(Bvh2Node);
  stats_.index_bytes = bvh_.triangle_ids.size() * sizeof(std::uint32_t);
  stats_.triangle_bytes = bvh_.triangles.size() * sizeof(PrecomputedTriangle);
  stats_.sah_cost = shape.sah_cost;
  stats_.sah_traversal_cost = options.sah_traversal_cost;
  stats_.sah_triangle_cost = options.sah_triangle_cost;
  stats_.build_ms = build_ms;
}

void Bvh2Accelerator::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
  detail::intersect_batch(bvh_, threads_, rays, hits);
}

void Bvh2Accelerator::occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
  detail::occluded_batch(bvh_, threads_, rays, occluded);
}

void Bvh2Accelerator::intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const {
  detail::intersect_counting_batch(bvh_, threads_, rays, hits, costs);
}

}  // namespace rtaccel::bvh
