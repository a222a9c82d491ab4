#include "rtaccel/all_hits.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "batch.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/traverse.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel {

namespace {

// A ray's crossings in order: by t, then triangle index.
bool nearer(const SurfaceHit& x, const SurfaceHit& y) { return x.t < y.t || (x.t == y.t && x.prim < y.prim); }

}  // namespace

AllHitsQuery::AllHitsQuery(const TriangleMesh& mesh, unsigned threads) : threads_(threads) {
  BuildOptions options;
  options.threads = threads;
  bvh_ = bvh::BinnedSahBuilder(options).build(mesh);
}

template <class Visit>
void AllHitsQuery::walk(const Ray& input, Visit&& visit) const {
  const TraceableRay traced(input);
  const Ray& ray = traced.ray;
  if (bvh_.nodes.empty() || is_degenerate_ray(ray)) return;
  const WatertightTest::RayData test_ray(ray);
  // Every leaf the interval reaches: the leaf never lowers tmax.
  bvh::traverse<bvh::Query::closest>(bvh_.nodes, ray, [&](std::uint32_t first, std::uint32_t count, float&) {
    for (std::uint32_t i = first; i < first + count; ++i) {
      TriangleHit hit;
      if (WatertightTest::intersect<true>(bvh_.triangles[i], test_ray, ray.tmin, ray.tmax, hit))
        visit(SurfaceHit{traced.to_caller_t(hit.t), bvh_.triangle_ids[i], hit.u, hit.v});
    }
    return false;
  });
}

void AllHitsQuery::hits(const Ray& ray, std::vector<SurfaceHit>& out) const {
  const std::size_t start = out.size();
  walk(ray, [&](const SurfaceHit& hit) { out.push_back(hit); });
  std::sort(out.begin() + std::ptrdiff_t(start), out.end(), nearer);
}

std::uint32_t AllHitsQuery::count(const Ray& ray) const {
  std::uint32_t crossings = 0;
  walk(ray, [&](const SurfaceHit&) { ++crossings; });
  return crossings;
}

void AllHitsQuery::count(std::span<const Ray> rays, std::span<std::uint32_t> counts) const {
  if (rays.size() != counts.size())
    throw std::invalid_argument("all hits: " + std::to_string(rays.size()) + " rays but " +
                                std::to_string(counts.size()) + " counts");
  detail::for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) counts[i] = count(rays[i]);
  });
}

void AllHitsQuery::hits(std::span<const Ray> rays, std::vector<std::size_t>& first,
                        std::vector<SurfaceHit>& out) const {
  // Counted first, then written from each ray's offset: one pass of each
  // over the threads, no per-ray allocation.
  std::vector<std::uint32_t> counts(rays.size());
  count(rays, counts);
  first.assign(rays.size() + 1, 0);
  for (std::size_t i = 0; i < rays.size(); ++i) first[i + 1] = first[i] + counts[i];
  out.assign(first.back(), SurfaceHit{});
  detail::for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      std::size_t at = first[i];
      walk(rays[i], [&](const SurfaceHit& hit) { out[at++] = hit; });
      std::sort(out.begin() + std::ptrdiff_t(first[i]), out.begin() + std::ptrdiff_t(at), nearer);
    }
  });
}

}  // namespace rtaccel
