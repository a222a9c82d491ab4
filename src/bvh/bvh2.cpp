#include <algorithm>

#include "build_input.hpp"
#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

BuildPrimitive primitive_of(const TriangleMesh& mesh, std::size_t i) {
  BuildPrimitive primitive;
  for (std::uint32_t vertex : mesh.indices[i]) primitive.bounds.extend(mesh.positions[vertex]);
  primitive.triangle_id = static_cast<std::uint32_t>(i);
  return primitive;
}

}  // namespace

std::vector<BuildPrimitive> make_build_primitives(const TriangleMesh& mesh) {
  // One pass: each triangle classified and, if valid, boxed while its
  // corners are in cache.
  std::vector<BuildPrimitive> primitives;
  reserve_on_huge_pages(primitives, mesh.indices.size());
  for (std::size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.classify(i) == TriangleFlag::valid) primitives.push_back(primitive_of(mesh, i));
  return primitives;
}

std::vector<BuildPrimitive> make_build_primitives(const TriangleMesh& mesh, bool parallel) {
  const std::size_t count = mesh.indices.size();
  if (!parallel || count <= kParallelPassThreshold) return make_build_primitives(mesh);
  // One pass: each chunk writes its valid triangles from its own start, then
  // the chunks close up their gaps in order (nothing moves when every
  // triangle is valid, as in most meshes): the serial order. Chunks smaller
  // than the other passes' share the few that a mesh of 64k-128k
  // triangles has evenly between threads.
  constexpr std::size_t kChunk = kParallelChunk / 4;
  const std::size_t chunks = (count + kChunk - 1) / kChunk;
  std::vector<std::size_t> valid(chunks, 0);
  std::vector<BuildPrimitive> primitives;
  resize_on_huge_pages(primitives, count);
  for_each_chunk(count, kChunk, [&](std::size_t chunk, std::size_t begin, std::size_t end) {
    std::size_t at = begin;
    for (std::size_t i = begin; i < end; ++i)
      if (mesh.classify(i) == TriangleFlag::valid) primitives[at++] = primitive_of(mesh, i);
    valid[chunk] = at - begin;
  });
  std::size_t end = 0;
  for (std::size_t c = 0; c < chunks; ++c) {
    const auto from = primitives.begin() + std::ptrdiff_t(c * kChunk);
    if (end != c * kChunk) std::copy(from, from + std::ptrdiff_t(valid[c]), primitives.begin() + std::ptrdiff_t(end));
    end += valid[c];
  }
  primitives.resize(end);
  return primitives;
}

std::vector<BuildPrimitive> make_build_primitives(std::span<const Aabb> boxes) {
  std::vector<BuildPrimitive> primitives;
  primitives.reserve(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Aabb& box = boxes[i];
    if (box.is_empty() || !is_finite(box.min) || !is_finite(box.max)) continue;
    primitives.push_back({box, 0.0f, static_cast<std::uint32_t>(i)});
  }
  return primitives;
}

Bvh2Shape measure_shape(const Bvh2& bvh, float traversal_cost, float triangle_cost) {
  Bvh2Shape shape;
  if (bvh.nodes.empty()) return shape;
  shape.nodes = bvh.nodes.size();
  double inner_area = 0, leaf_area_times_triangles = 0;
  std::size_t leaf_triangles = 0;
  // Depth of each node, propagated from parent to children (children always
  // come after their parent in the array).
  std::vector<unsigned> depth(bvh.nodes.size(), 0);
  for (std::size_t i = 0; i < bvh.nodes.size(); ++i) {
    const Bvh2Node& node = bvh.nodes[i];
    const double area = node.bounds().half_area();
    shape.max_depth = std::max(shape.max_depth, depth[i]);
    if (node.is_leaf()) {
      ++shape.leaves;
      leaf_triangles += node.triangle_count;
      shape.max_leaf_triangles = std::max<std::size_t>(shape.max_leaf_triangles, node.triangle_count);
      leaf_area_times_triangles += area * node.triangle_count;
    } else {
      inner_area += area;
      depth[node.first_index] = depth[node.first_index + 1] = depth[i] + 1;
    }
  }
  shape.mean_leaf_triangles = double(leaf_triangles) / double(shape.leaves);
  const double root_area = bvh.nodes[0].bounds().half_area();
  if (root_area > 0)
    shape.sah_cost = (traversal_cost * inner_area + triangle_cost * leaf_area_times_triangles) / root_area;
  return shape;
}

}  // namespace rtaccel::bvh
