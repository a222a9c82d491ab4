// The wide BVH's batch path: a batch is put in traversal order and traced
// in that order (src/bvh/ordered_batch.hpp). Its answers must be each ray's
// own, bit for bit naive's, whatever else is in the batch: camera rays (one
// origin: traced in their own order), rays towards one light and bounce
// rays (ordered), with degenerate, NaN, negative-tmin, axis-parallel and
// badly scaled rays mixed in, on every kernel and thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "bvh/ray_order.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool isa_available(const std::string &isa) {
  if (isa == "avx2")
    return bvh::cpu_has_avx2();
  if (isa == "avx512")
    return bvh::cpu_has_avx512();
  return true;
}

// Every 5th ray of `rays` replaced by one of the unusual rays, so that they
// land among ordinary ones in every part of the order.
std::vector<Ray> with_unusual_rays(std::vector<Ray> rays) {
  for (std::size_t i = 3, n = 0; i < rays.size(); i += 5, ++n) {
    Ray &ray = rays[i];
    switch (n % 9) {
    case 0:
      ray.org.x = kNaN;
      break; // NaN origin: rejected
    case 1:
      ray.tmin = 0.75f, ray.tmax = 0.5f;
      break; // tmin > tmax: rejected
    case 2:
      ray.tmin = -1.0f;
      break; // starts behind its origin
    case 3:
      ray.dir.x = 0.0f;
      break; // parallel to an axis
    case 4:
      ray.dir =
          Vec3f(ray.dir.x * 0x1p40f, ray.dir.y * 0x1p40f, ray.dir.z * 0x1p40f);
      break; // rescaled
    case 5:
      ray.dir = Vec3f(ray.dir.x * 0x1p-40f, ray.dir.y * 0x1p-40f,
                      ray.dir.z * 0x1p-40f);
      break;
    case 6:
      ray.tmax = kInf;
      break;
    case 7:
      ray.tmin = kNaN;
      break;
    default:
      ray.dir = Vec3f(-ray.dir.x, ray.dir.y, ray.dir.z);
      break; // another octant
    }
  }
  return rays;
}

struct BatchCase {
  std::string accel, isa;
  unsigned threads;
};

class OrderedBatch : public ::testing::TestWithParam<BatchCase> {};

TEST_P(OrderedBatch, EveryRayGetsNaivesAnswer) {
  const BatchCase batch = GetParam();
  if (!isa_available(batch.isa))
    GTEST_SKIP() << "no " << batch.isa << " on this CPU or build";
  // A closed sphere most camera rays hit, and clusters most miss.
  const std::vector<TriangleMesh> meshes = {gen::displaced_sphere(14),
                                            gen::clustered_triangles(4000, 11)};
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh &mesh = meshes[m];
    BuildOptions options;
    options.accel = batch.accel;
    options.wide_isa = batch.isa;
    options.threads = batch.threads;
    const auto accel = make_accelerator(mesh, options);
    const auto reference = naive::TriangleList::build(mesh);
    const auto generator = test::build(mesh, "bvh-sah");
    gen::RayOptions ray_options;
    ray_options.width = 72; // 5,184 rays: several tasks, packets of every width
    ray_options.height = 56;
    for (gen::RayKind kind :
         {gen::RayKind::primary, gen::RayKind::shadow, gen::RayKind::diffuse}) {
      for (bool unusual : {false, true}) {
        std::vector<Ray> rays =
            gen::generate_rays(kind, mesh, *generator, ray_options);
        if (unusual)
          rays = with_unusual_rays(std::move(rays));
        const std::vector<Hit> hits = test::trace_closest(*accel, rays);
        const std::vector<std::uint8_t> occluded =
            test::trace_any(*accel, rays);
        std::size_t mismatches = 0, reference_hits = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
          const Hit want = reference.intersect<WatertightTest>(rays[i]);
          reference_hits += want.is_hit();
          const bool same = want.prim == hits[i].prim && want.t == hits[i].t &&
                            want.u == hits[i].u && want.v == hits[i].v;
          if (!same && ++mismatches <= 5)
            ADD_FAILURE() << gen::to_string(kind)
                          << (unusual ? " with unusual rays" : "") << " ray "
                          << i << ": prim " << hits[i].prim << " t "
                          << hits[i].t << " vs naive prim " << want.prim
                          << " t " << want.t;
          if (occluded[i] != (want.is_hit() ? 1 : 0) && ++mismatches <= 5)
            ADD_FAILURE() << gen::to_string(kind) << " ray " << i
                          << ": occluded " << int(occluded[i]);
        }
        EXPECT_EQ(mismatches, 0u);
        if (m == 0 && kind == gen::RayKind::primary) {
          EXPECT_GT(reference_hits, rays.size() / 8);
        }
      }
    }
  }
}

// A mesh with nothing to hit (no triangles, or only degenerate ones) has
// an empty tree: a batch coherent enough to be ordered and traced as
// streams must still miss with every ray, not walk a root that is not there.
TEST_P(OrderedBatch, MeshesWithoutTrianglesMissEveryRay) {
  const BatchCase batch = GetParam();
  if (!isa_available(batch.isa))
    GTEST_SKIP() << "no " << batch.isa << " on this CPU or build";
  TriangleMesh degenerate;
  degenerate.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  degenerate.indices = {{0, 1, 2}, {0, 0, 1}};
  // 4,096 parallel rays from a grid of origins: ordered, one octant, in
  // runs long and coherent enough to be streams.
  std::vector<Ray> rays;
  for (int i = 0; i < 4096; ++i)
    rays.push_back(test::make_ray({float(i % 64) / 32.0f, float(i / 64) / 32.0f, -1.0f},
                                  {0.01f, 0.02f, 1.0f}));
  for (const TriangleMesh &mesh : {TriangleMesh{}, degenerate}) {
    BuildOptions options;
    options.accel = batch.accel;
    options.wide_isa = batch.isa;
    options.threads = batch.threads;
    const auto accel = make_accelerator(mesh, options);
    const std::vector<Hit> hits = test::trace_closest(*accel, rays);
    const std::vector<std::uint8_t> occluded = test::trace_any(*accel, rays);
    std::size_t reported = 0;
    for (std::size_t i = 0; i < rays.size(); ++i)
      reported += hits[i].is_hit() + occluded[i];
    EXPECT_EQ(reported, 0u) << mesh.triangle_count() << " triangles";
  }
}

std::vector<BatchCase> batch_cases() {
  std::vector<BatchCase> cases;
  for (const char *accel : {"bvh4", "bvh8"})
    for (const char *isa : {"portable", "avx2", "avx512"})
      for (unsigned threads : {1u, 2u})
        cases.push_back({accel, isa, threads});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(EveryKernel, OrderedBatch,
                         ::testing::ValuesIn(batch_cases()),
                         [](const auto &test_info) {
                           return test_info.param.accel + "_" +
                                  test_info.param.isa + "_" +
                                  std::to_string(test_info.param.threads) +
                                  "threads";
                         });

// The order: a permutation, octants in ascending order, the same on one
// thread and spread over the arena.
TEST(RayOrder, IsAPermutationGroupedByOctant) {
  const TriangleMesh mesh = gen::uniform_triangles(2000, 3);
  const auto generator = test::build(mesh, "bvh-sah");
  gen::RayOptions ray_options;
  ray_options.width = 300;
  ray_options.height = 300;
  const std::vector<Ray> rays = with_unusual_rays(
      gen::generate_rays(gen::RayKind::diffuse, mesh, *generator, ray_options));
  std::vector<std::uint32_t> order(rays.size()), parallel_order(rays.size());
  bvh::RayOrderScratch scratch;
  bvh::order_rays_for_traversal(rays, order.data(), false, scratch);
  bvh::order_rays_for_traversal(rays, parallel_order.data(), true, scratch);
  EXPECT_EQ(order, parallel_order);
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i)
    ASSERT_EQ(sorted[i], i);
  for (std::size_t i = 1; i < order.size(); ++i)
    ASSERT_LE(bvh::direction_octant(rays[order[i - 1]].dir),
              bvh::direction_octant(rays[order[i]].dir))
        << i;
}

// A camera's rays (one origin) are ordered along their directions; and an
// empty batch is no error.
TEST(RayOrder, OneOriginAndEmptyBatches) {
  // 64 directions 1 apart in x over [1, 64]: one cell each, in reverse order.
  std::vector<Ray> rays;
  for (int i = 0; i < 64; ++i)
    rays.push_back(test::make_ray({0, 0, 0}, {float(64 - i), 1.0f, 1.0f}));
  std::vector<std::uint32_t> order(rays.size());
  bvh::RayOrderScratch scratch;
  bvh::order_rays_for_traversal(rays, order.data(), false, scratch);
  // One octant; the curve along x alone runs from the smallest x up.
  for (std::size_t i = 1; i < order.size(); ++i)
    EXPECT_LT(rays[order[i - 1]].dir.x, rays[order[i]].dir.x);
  EXPECT_FALSE(bvh::ordering_pays(rays));
  bvh::order_rays_for_traversal({}, nullptr, true, scratch);
}

} // namespace
} // namespace rtaccel
