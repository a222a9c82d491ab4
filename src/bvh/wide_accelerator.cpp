#include "wide_accelerator.hpp"

#include <chrono>
#include <string>

#include "../batch.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "wide_kernels.hpp"

namespace rtaccel::bvh {

namespace {

template <int Width>
class WideAccelerator final : public Accelerator {
 public:
  WideAccelerator(WideBvh<Width> bvh, const BuildOptions& options, WideIsa isa, AccelStats stats)
      : bvh_(std::move(bvh)),
        kernels_(wide_kernels<Width>(isa)),
        threads_(options.threads),
        test_(options.triangle_test),
        stats_(std::move(stats)) {}

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    detail::check_batch_sizes(rays.size(), hits.size());
    detail::for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      kernels_.intersect(bvh_, test_, rays.data() + begin, hits.data() + begin, end - begin);
    });
  }
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    detail::check_batch_sizes(rays.size(), occluded.size());
    detail::for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      kernels_.occluded(bvh_, test_, rays.data() + begin, occluded.data() + begin, end - begin);
    });
  }
  void intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const override {
    detail::check_batch_sizes(rays.size(), hits.size());
    detail::check_batch_sizes(rays.size(), costs.size());
    detail::for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      kernels_.intersect_counting(bvh_, test_, rays.data() + begin, hits.data() + begin, costs.data() + begin,
                                  end - begin);
    });
  }
  AccelStats stats() const override { return stats_; }

 private:
  WideBvh<Width> bvh_;
  WideKernels<Width> kernels_;
  unsigned threads_;
  TriangleTest test_;
  AccelStats stats_;
};

}  // namespace

template <int Width>
std::unique_ptr<Accelerator> make_wide_accelerator(const TriangleMesh& mesh, const BuildOptions& options) {
  const WideIsa isa = resolve_wide_isa(options.wide_isa);
  const auto start = std::chrono::steady_clock::now();
  WideBvh<Width> bvh = collapse_to_wide<Width>(BinnedSahBuilder(options).build(mesh));
  const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  AccelStats stats;
  stats.accel = "bvh" + std::to_string(Width);
  stats.triangles = mesh.triangle_count();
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
  return std::make_unique<WideAccelerator<Width>>(std::move(bvh), options, isa, std::move(stats));
}

template std::unique_ptr<Accelerator> make_wide_accelerator<4>(const TriangleMesh&, const BuildOptions&);
template std::unique_ptr<Accelerator> make_wide_accelerator<8>(const TriangleMesh&, const BuildOptions&);

}  // namespace rtaccel::bvh
