// Compact wide BVHs (leaves of triangle ids that read the caller's mesh):
// the same answers as naive, bit for bit, through every query path (batch,
// one ray per call, counting, filtered); the caller's mesh shared, not
// copied, and kept alive; their bytes; what they refuse (refit, save).
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "rtaccel/saved_structure.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

// A sphere and a uniform soup, with one triangle of each kind that no
// structure holds: an index out of range, a repeated vertex, a NaN corner.
std::shared_ptr<const TriangleMesh> mesh_with_invalid_triangles() {
  TriangleMesh mesh = gen::displaced_sphere(12);
  const TriangleMesh soup = gen::uniform_triangles(1500, 4);
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), soup.positions.begin(), soup.positions.end());
  for (const auto& tri : soup.indices) mesh.indices.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  const auto extra = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.push_back({std::numeric_limits<float>::quiet_NaN(), 0, 0});
  mesh.indices.push_back({extra + 7, 0, 1});
  mesh.indices.push_back({0, 0, 1});
  mesh.indices.push_back({extra, 0, 1});
  return std::make_shared<const TriangleMesh>(std::move(mesh));
}

// Accepts even triangles only, inline (naive) and through HitFilter.
struct EvenTriangles {
  static constexpr bool kActive = true;
  bool operator()(const Hit& candidate) const { return candidate.prim % 2 == 0; }
};
bool accept_even(const void*, const Ray&, const Hit& candidate) { return candidate.prim % 2 == 0; }

bool same_hit(const Hit& a, const Hit& b) { return a.prim == b.prim && a.t == b.t && a.u == b.u && a.v == b.v; }

TEST(CompactBvh, AnswersAsNaiveOnEveryQueryPath) {
  const std::shared_ptr<const TriangleMesh> mesh = mesh_with_invalid_triangles();
  const auto reference = naive::TriangleList::build(*mesh);
  const auto generator = test::build(*mesh, "bvh-sah");
  for (const char* accel : {"bvh8", "bvh8-compact"}) {
    for (const char* builder : {"sah", "morton"}) {
      BuildOptions options;
      options.accel = accel;
      options.wide_builder = builder;
      options.threads = 2;
      const auto compact = make_compact_accelerator(mesh, options);
      const std::string what = std::string(accel) + " " + builder;
      EXPECT_EQ(compact->stats().accel, "bvh8-compact") << what;
      EXPECT_EQ(compact->stats().valid_triangles, mesh->validate().valid) << what;
      gen::RayOptions ray_options;
      ray_options.width = 40;
      ray_options.height = 32;
      for (gen::RayKind kind : {gen::RayKind::primary, gen::RayKind::diffuse, gen::RayKind::random}) {
        const std::vector<Ray> rays = gen::generate_rays(kind, *mesh, *generator, ray_options);
        const std::vector<Hit> batch = test::trace_closest(*compact, rays);
        const std::vector<std::uint8_t> occluded = test::trace_any(*compact, rays);
        std::vector<Hit> counted(rays.size()), filtered(rays.size());
        std::vector<RayCost> costs(rays.size());
        compact->intersect_counting(rays, counted, costs);
        // A filter that rejects odd triangles, against naive on the even ones.
        compact->intersect_filtered(rays, filtered, HitFilter{&accept_even, nullptr});
        std::size_t mismatches = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
          const Hit want = reference.intersect<WatertightTest>(rays[i]);
          Hit single;
          compact->intersect(std::span<const Ray>(&rays[i], 1), std::span<Hit>(&single, 1));
          const Hit want_even = reference.intersect<WatertightTest>(rays[i], bvh::NoTraversalCounters{}, EvenTriangles{});
          const bool ok = same_hit(batch[i], want) && same_hit(single, want) && same_hit(counted[i], want) &&
                          occluded[i] == (want.is_hit() ? 1 : 0) && same_hit(filtered[i], want_even);
          if (!ok && ++mismatches <= 3)
            ADD_FAILURE() << what << " " << gen::to_string(kind) << " ray " << i << ": prim " << batch[i].prim
                          << " vs naive " << want.prim;
        }
        EXPECT_EQ(mismatches, 0u) << what << " " << gen::to_string(kind);
      }
    }
  }
}

TEST(CompactBvh, SharesTheCallersMeshAndKeepsItAlive) {
  auto mesh = std::make_shared<const TriangleMesh>(gen::uniform_triangles(20000, 5));
  const TriangleMesh copy = *mesh;
  BuildOptions options;
  const auto compact = make_compact_accelerator(mesh, options);
  EXPECT_EQ(mesh.use_count(), 2);  // the caller's and the structure's
  const AccelStats stats = compact->stats();
  EXPECT_EQ(stats.mesh_copy_bytes, 0u);
  EXPECT_EQ(stats.triangle_bytes, 0u);
  // Four bytes of id per triangle; a leaf's last pack part-filled; at most
  // half a block free after each node's leaves (they share blocks).
  EXPECT_GE(stats.index_bytes, 20000u * 4);
  const std::size_t inner = stats.nodes - stats.leaves;
  EXPECT_LE(stats.index_bytes, 16 * (stats.leaves + 20000 / 4 + inner) + 4 * inner);  // and the node list
  const AccelStats full = test::build(copy, "bvh8")->stats();
  EXPECT_LT(stats.total_bytes() * 2, full.total_bytes()) << "compact " << stats.total_bytes() << " vs "
                                                         << full.total_bytes();
  // The caller lets go of its mesh: the structure still reads it.
  mesh.reset();
  const auto reference = naive::TriangleList::build(copy);
  const auto generator = test::build(copy, "bvh-sah");
  gen::RayOptions ray_options;
  ray_options.width = 32;
  ray_options.height = 32;
  const std::vector<Ray> rays = gen::generate_rays(gen::RayKind::diffuse, copy, *generator, ray_options);
  const std::vector<Hit> hits = test::trace_closest(*compact, rays);
  for (std::size_t i = 0; i < rays.size(); ++i)
    ASSERT_TRUE(same_hit(hits[i], reference.intersect<WatertightTest>(rays[i]))) << "ray " << i;
}

TEST(CompactBvh, ByNameKeepsItsOwnCopyAndCountsIt) {
  const TriangleMesh mesh = gen::displaced_sphere(10);
  const AccelStats stats = test::build(mesh, "bvh8-compact")->stats();
  EXPECT_EQ(stats.accel, "bvh8-compact");
  EXPECT_EQ(stats.mesh_copy_bytes, mesh.positions.size() * sizeof(Vec3f) + mesh.indices.size() * 12);
  EXPECT_EQ(stats.total_bytes(), stats.node_bytes + stats.index_bytes + stats.mesh_copy_bytes);
}

TEST(CompactBvh, RefusesWhatItCannotDo) {
  auto mesh = std::make_shared<const TriangleMesh>(gen::displaced_sphere(8));
  BuildOptions options;
  const auto compact = make_compact_accelerator(mesh, options);
  EXPECT_FALSE(compact->can_refit());
  EXPECT_FALSE(compact->refit(*mesh));
  EXPECT_THROW(save_structure(*compact), InvalidOptions);
  EXPECT_THROW(make_compact_accelerator(nullptr, options), InvalidOptions);
  for (const char* other : {"grid", "bvh4"}) {
    options.accel = other;
    EXPECT_THROW(make_compact_accelerator(mesh, options), InvalidOptions) << other;
  }
  options.accel = "bvh8";
  options.sah_bins = 1;  // the options are checked as make_accelerator checks them
  EXPECT_THROW(make_compact_accelerator(mesh, options), InvalidOptions);
}

TEST(CompactBvh, EmptyMeshMissesEveryRay) {
  auto mesh = std::make_shared<const TriangleMesh>();
  const auto compact = make_compact_accelerator(mesh, BuildOptions{});
  const std::vector<Ray> rays(100, test::make_ray({0, 0, -1}, {0, 0, 1}));
  for (const Hit& hit : test::trace_closest(*compact, rays)) EXPECT_FALSE(hit.is_hit());
  for (std::uint8_t o : test::trace_any(*compact, rays)) EXPECT_EQ(o, 0);
}

}  // namespace
}  // namespace rtaccel
