#include "naive_accelerator.hpp"

#include <chrono>

#include "../structure_accelerator.hpp"
#include "rtaccel/naive/naive.hpp"

namespace rtaccel::naive {

namespace {

// Refitting the reference structure is copying the moved triangles.
struct TriangleListTracer : detail::InlineTracer<TriangleList> {
  bool can_refit() const { return true; }
  template <class Visit>
  void for_each_triangle_id(Visit&& visit) const {
    for (const std::uint32_t id : structure.triangle_ids) visit(id);
  }
  void refit(const TriangleMesh& mesh, unsigned) {
    for (std::size_t i = 0; i < structure.triangles.size(); ++i)
      structure.triangles[i] = mesh.vertices(structure.triangle_ids[i]);
  }
  double sah_cost(float, float) const { return 0.0; }
};

}  // namespace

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
  return std::make_unique<detail::StructureAccelerator<TriangleListTracer>>(TriangleListTracer{{std::move(list)}}, options, std::move(stats));
}

}  // namespace rtaccel::naive
