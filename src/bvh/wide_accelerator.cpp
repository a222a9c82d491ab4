#include "wide_accelerator.hpp"

#include <chrono>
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

namespace rtaccel::bvh {

namespace {

// The wide tree and the kernel chosen for it: each range crosses into the
// kernel once.
template <int Width>
struct WideTracer {
  WideBvh<Width> bvh;
  WideKernels<Width> kernels;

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
  bool can_refit() const { return true; }
  template <class Visit>
  void for_each_triangle_id(Visit&& visit) const {
    bvh::for_each_triangle_id(bvh, visit);
  }
  void refit(const TriangleMesh& mesh, unsigned threads) { bvh::refit(bvh, mesh, threads); }
  double sah_cost(float traversal_cost, float triangle_cost) const {
    return wide_sah_cost(bvh, traversal_cost, triangle_cost);
  }
  std::vector<std::byte> save(std::size_t mesh_triangles) const { return save_wide(bvh, mesh_triangles); }
};

// The accelerator over a built or loaded tree, with its statistics.
template <int Width>
std::unique_ptr<Accelerator> wide_accelerator(WideBvh<Width> bvh, std::size_t mesh_triangles, WideIsa isa,
                                              const BuildOptions& options, double build_ms) {
  AccelStats stats;
  stats.accel = "bvh" + std::to_string(Width);
  stats.triangles = mesh_triangles;
  stats.valid_triangles = bvh.triangle_references;
  std::size_t leaves = 0, leaf_triangles = 0, max_leaf = 0;
  for (std::uint32_t node_block : bvh.node_blocks) {
    const WideNode<Width>& node = bvh.node(node_block);
    for (int slot = 0; slot < Width; ++slot) {
      if (!ChildRef::is_leaf(node.child[slot]) || node.bounds[0][slot] > node.bounds[3][slot]) continue;
      const std::size_t triangles = bvh.leaf_triangles(node.child[slot]);
      ++leaves;
      leaf_triangles += triangles;
      max_leaf = std::max(max_leaf, triangles);
    }
  }
  stats.leaves = leaves;
  stats.nodes = bvh.node_blocks.size() + leaves;  // AccelStats counts leaves as nodes
  stats.max_depth = bvh.max_depth;
  stats.mean_leaf_triangles = leaves == 0 ? 0.0 : double(leaf_triangles) / double(leaves);
  stats.max_leaf_triangles = max_leaf;
  stats.bytes_per_node = sizeof(WideNode<Width>);
  stats.node_bytes = bvh.node_blocks.size() * sizeof(WideNode<Width>);
  // A pack's ids map leaf order back to mesh triangles; the rest is vertices.
  stats.index_bytes = bvh.pack_count * sizeof(TrianglePack::id);
  stats.triangle_bytes = bvh.pack_count * (sizeof(TrianglePack) - sizeof(TrianglePack::id));
  stats.sah_cost = wide_sah_cost(bvh, options.sah_traversal_cost, options.sah_triangle_cost);
  stats.sah_traversal_cost = options.sah_traversal_cost;
  stats.sah_triangle_cost = options.sah_triangle_cost;
  stats.build_ms = build_ms;
  stats.triangle_test = to_string(options.triangle_test);
  stats.simd = to_string(isa);
  return std::make_unique<detail::StructureAccelerator<WideTracer<Width>>>(
      WideTracer<Width>{std::move(bvh), wide_kernels<Width>(isa)}, options, std::move(stats));
}

}  // namespace

template <int Width>
std::unique_ptr<Accelerator> make_wide_accelerator(const TriangleMesh& mesh, const BuildOptions& options) {
  const WideIsa isa = resolve_wide_isa(options.wide_isa);
  const auto start = std::chrono::steady_clock::now();
  if (options.wide_builder != "sah" && options.wide_builder != "morton")
    throw InvalidOptions("wide_builder must be sah or morton, got '" + options.wide_builder + "'");
  // Morton leaves of up to two packs: against leaves of one, measured on
  // armadillo, bunny00, refined_elephant and the 1M soups, the build took
  // 0.6x as long, the tree 0.75x the bytes, and traced 1.0–1.1x as fast.
  WideBvh<Width> bvh = collapse_to_wide<Width>(options.wide_builder == "morton"
                                                   ? MortonBuilder(options, 2 * kPackWidth).build(mesh)
                                                   : BinnedSahBuilder(options, kPackWidth).build(mesh));
  const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return wide_accelerator<Width>(std::move(bvh), mesh.triangle_count(), isa, options, build_ms);
}

template <int Width>
std::unique_ptr<Accelerator> load_wide_accelerator(std::span<const std::byte> bytes, const BuildOptions& options) {
  const WideIsa isa = resolve_wide_isa(options.wide_isa);
  LoadedWide facts;
  WideBvh<Width> bvh = load_wide<Width>(bytes, facts);
  return wide_accelerator<Width>(std::move(bvh), facts.mesh_triangles, isa, options, 0.0);
}

template std::unique_ptr<Accelerator> make_wide_accelerator<4>(const TriangleMesh&, const BuildOptions&);
template std::unique_ptr<Accelerator> make_wide_accelerator<8>(const TriangleMesh&, const BuildOptions&);
template std::unique_ptr<Accelerator> load_wide_accelerator<4>(std::span<const std::byte>, const BuildOptions&);
template std::unique_ptr<Accelerator> load_wide_accelerator<8>(std::span<const std::byte>, const BuildOptions&);

}  // namespace rtaccel::bvh
