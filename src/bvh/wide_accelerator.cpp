#include "wide_accelerator.hpp"

#include <chrono>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "../structure_accelerator.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/morton_builder.hpp"
#include "rtaccel/bvh/refit.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "ordered_batch.hpp"
#include "wide_kernels.hpp"
#include "wide_serialize.hpp"
#include "wide_shape.hpp"

namespace rtaccel::bvh {

namespace {

// The wide tree and the kernel chosen for it: each range crosses into the
// kernel once.
template <int Width>
struct WideTracer {
  WideBvh<Width> bvh;
  WideKernels<Width> kernels;
  // The compact layout's mesh (bvh.positions and bvh.indices point into
  // it), kept alive as long as the tree; null for the vertex layout.
  std::shared_ptr<const TriangleMesh> compact_mesh;

  // The batch API: the batch in traversal order (ordered_batch.hpp), the
  // ordering's cost included.
  // A few rays (a renderer's one ray per call) go straight to the plain
  // loop: every layer of the ordered path costs per call.
  void intersect_batch(TriangleTest test, unsigned threads, std::span<const Ray> rays, std::span<Hit> hits) const {
    if (rays.size() < kOrderedBatchMinRays) {
      kernels.intersect(bvh, test, rays.data(), hits.data(), rays.size());
      return;
    }
    trace_ordered_batch(
        threads, rays, hits.data(),
        [&](const Ray* some, Hit* out, std::size_t count) {
          kernels.intersect_ordered(bvh, test, some, nullptr, count, out);
        },
        [&](const Ray* all, const std::uint32_t* order, std::size_t count, Hit* out) {
          kernels.intersect_ordered(bvh, test, all, order, count, out);
        });
  }
  void occluded_batch(TriangleTest test, unsigned threads, std::span<const Ray> rays,
                      std::span<std::uint8_t> occluded) const {
    if (rays.size() < kOrderedBatchMinRays) {
      kernels.occluded(bvh, test, rays.data(), occluded.data(), rays.size());
      return;
    }
    trace_ordered_batch(
        threads, rays, occluded.data(),
        [&](const Ray* some, std::uint8_t* out, std::size_t count) {
          kernels.occluded_ordered(bvh, test, some, nullptr, count, out);
        },
        [&](const Ray* all, const std::uint32_t* order, std::size_t count, std::uint8_t* out) {
          kernels.occluded_ordered(bvh, test, all, order, count, out);
        });
  }
  void intersect(TriangleTest test, const Ray* rays, Hit* hits, std::size_t count) const {
    kernels.intersect(bvh, test, rays, hits, count);
  }
  void occluded(TriangleTest test, const Ray* rays, std::uint8_t* occluded, std::size_t count) const {
    kernels.occluded(bvh, test, rays, occluded, count);
  }
  void intersect_counting(TriangleTest test, const Ray* rays, Hit* hits, RayCost* costs, std::size_t count) const {
    kernels.intersect_counting(bvh, test, rays, hits, costs, count);
  }
  void intersect_filtered(TriangleTest test, const Ray* rays, Hit* hits, std::size_t count,
                          const HitFilter& filter) const {
    kernels.intersect_filtered(bvh, test, rays, hits, count, filter);
  }
  void occluded_filtered(TriangleTest test, const Ray* rays, std::uint8_t* occluded, std::size_t count,
                         const HitFilter& filter) const {
    kernels.occluded_filtered(bvh, test, rays, occluded, count, filter);
  }
  // The compact layout's tree reads the mesh it shares, which a refit to
  // another mesh would leave behind; rebuilt instead.
  bool can_refit() const { return compact_mesh == nullptr; }
  template <class Visit>
  void for_each_triangle_id(Visit&& visit) const {
    bvh::for_each_triangle_id(bvh, visit);
  }
  void refit(const TriangleMesh& mesh, unsigned threads) { bvh::refit(bvh, mesh, threads); }
  double sah_cost(float traversal_cost, float triangle_cost) const {
    return wide_sah_cost(bvh, traversal_cost, triangle_cost);
  }
  std::vector<std::byte> save(std::size_t mesh_triangles) const {
    if (compact_mesh != nullptr)
      throw InvalidOptions("bvh" + std::to_string(Width) +
                           "-compact cannot be saved: its leaves index the mesh, which the file would not hold");
    return save_wide(bvh, mesh_triangles);
  }
};

// The accelerator over a built or loaded tree, with its statistics.
// mesh: the compact layout's (shared or copied) mesh; mesh_copy_bytes: what
// the structure's own copy of it takes (0 when it shares the caller's).
// shape: the tree's, with options' SAH constants (from the collapse, or
// measure_wide_shape).
template <int Width>
std::unique_ptr<Accelerator> wide_accelerator(WideBvh<Width> bvh, const WideShape& shape, std::size_t mesh_triangles,
                                              WideIsa isa, const BuildOptions& options, double build_ms,
                                              std::shared_ptr<const TriangleMesh> mesh = nullptr,
                                              std::size_t mesh_copy_bytes = 0) {
  AccelStats stats;
  stats.accel = "bvh" + std::to_string(Width) + (mesh != nullptr ? "-compact" : "");
  stats.triangles = mesh_triangles;
  stats.valid_triangles = bvh.triangle_references;
  stats.leaves = shape.leaves;
  stats.nodes = bvh.node_blocks.size() + shape.leaves;  // AccelStats counts leaves as nodes
  stats.max_depth = bvh.max_depth;
  stats.mean_leaf_triangles = shape.leaves == 0 ? 0.0 : double(shape.leaf_triangles) / double(shape.leaves);
  stats.max_leaf_triangles = shape.max_leaf_triangles;
  stats.bytes_per_node = sizeof(WideNode<Width>);
  stats.node_bytes = bvh.node_blocks.size() * sizeof(WideNode<Width>);
  // A pack's ids map leaf order back to mesh triangles; the rest is vertices.
  if (bvh.leaves == WideLeaves::index_packs) {
    // Every block past the nodes: the packs, and the free half a node's
    // last leaf may leave.
    stats.index_bytes = (bvh.blocks.size() - bvh.node_blocks.size() * WideBvh<Width>::kNodeBlocks) *
                        sizeof(typename WideBvh<Width>::Block);
    stats.triangle_bytes = 0;
    stats.mesh_copy_bytes = mesh_copy_bytes;
  } else {
    stats.index_bytes = bvh.pack_count * sizeof(TrianglePack::id);
    stats.triangle_bytes = bvh.pack_count * (sizeof(TrianglePack) - sizeof(TrianglePack::id));
  }
  // The list of the nodes' blocks (statistics, refit, saving) is the tree's too.
  stats.index_bytes += bvh.node_blocks.size() * sizeof(std::uint32_t);
  stats.sah_cost = shape.sah_cost;
  stats.sah_traversal_cost = options.sah_traversal_cost;
  stats.sah_triangle_cost = options.sah_triangle_cost;
  stats.build_ms = build_ms;
  stats.triangle_test = to_string(options.triangle_test);
  stats.simd = to_string(isa);
  return std::make_unique<detail::StructureAccelerator<WideTracer<Width>>>(
      WideTracer<Width>{std::move(bvh), wide_kernels<Width>(isa, bvh.leaves), std::move(mesh)}, options, std::move(stats));
}

template <int Width>
WideBvh<Width> build_wide(const TriangleMesh& mesh, const BuildOptions& options, WideLeaves leaves,
                          WideShape& shape) {
  if (options.wide_builder != "sah" && options.wide_builder != "morton")
    throw InvalidOptions("wide_builder must be sah or morton, got '" + options.wide_builder + "'");
  // Morton leaves of up to two packs: against leaves of one, measured on
  // armadillo, bunny00, refined_elephant and the 1M soups, the build took
  // 0.6x as long, the tree 0.75x the bytes, and traced 1.0–1.1x as fast.
  // The BVH2 keeps the triangles' ids only: the collapse reads their
  // corners from the mesh.
  const Bvh2 binary = options.wide_builder == "morton"
                          ? MortonBuilder(options, 2 * kPackWidth).build(mesh, LeafData::ids_only)
                          : BinnedSahBuilder(options, kPackWidth).build(mesh, LeafData::ids_only);
  return collapse_to_wide<Width>(binary, leaves, options.sah_traversal_cost, options.sah_triangle_cost, shape,
                                 options.threads, &mesh);
}

double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

template <int Width>
std::unique_ptr<Accelerator> make_wide_accelerator(const TriangleMesh& mesh, const BuildOptions& options) {
  const WideIsa isa = resolve_wide_isa(options.wide_isa);
  const auto start = std::chrono::steady_clock::now();
  WideShape shape;
  WideBvh<Width> bvh = build_wide<Width>(mesh, options, WideLeaves::vertex_packs, shape);
  return wide_accelerator<Width>(std::move(bvh), shape, mesh.triangle_count(), isa, options, elapsed_ms(start));
}

template <int Width>
std::unique_ptr<Accelerator> make_compact_wide_accelerator(std::shared_ptr<const TriangleMesh> mesh,
                                                           const BuildOptions& options, std::size_t mesh_copy_bytes) {
  if (mesh == nullptr) throw InvalidOptions("a compact structure needs a mesh, got a null pointer");
  const WideIsa isa = resolve_wide_isa(options.wide_isa);
  const auto start = std::chrono::steady_clock::now();
  WideShape shape;
  WideBvh<Width> bvh = build_wide<Width>(*mesh, options, WideLeaves::index_packs, shape);
  bvh.positions = mesh->positions.data();
  bvh.indices = mesh->indices.data();
  const std::size_t triangles = mesh->triangle_count();  // before the move below
  return wide_accelerator<Width>(std::move(bvh), shape, triangles, isa, options, elapsed_ms(start), std::move(mesh),
                                 mesh_copy_bytes);
}

template <int Width>
std::unique_ptr<Accelerator> load_wide_accelerator(std::span<const std::byte> bytes, const BuildOptions& options) {
  const WideIsa isa = resolve_wide_isa(options.wide_isa);
  LoadedWide facts;
  WideBvh<Width> bvh = load_wide<Width>(bytes, facts);
  const WideShape shape = measure_wide_shape(bvh, options.sah_traversal_cost, options.sah_triangle_cost);
  return wide_accelerator<Width>(std::move(bvh), shape, facts.mesh_triangles, isa, options, 0.0);
}

template std::unique_ptr<Accelerator> make_wide_accelerator<4>(const TriangleMesh&, const BuildOptions&);
template std::unique_ptr<Accelerator> make_wide_accelerator<8>(const TriangleMesh&, const BuildOptions&);
template std::unique_ptr<Accelerator> make_compact_wide_accelerator<8>(std::shared_ptr<const TriangleMesh>,
                                                                       const BuildOptions&, std::size_t);
template std::unique_ptr<Accelerator> load_wide_accelerator<4>(std::span<const std::byte>, const BuildOptions&);
template std::unique_ptr<Accelerator> load_wide_accelerator<8>(std::span<const std::byte>, const BuildOptions&);

}  // namespace rtaccel::bvh
