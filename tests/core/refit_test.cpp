// Refit: after every frame of an animation the refitted structure returns
// exactly the hits of naive built fresh on the deformed mesh.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/refit.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

using test::make_ray;

// A smooth wave travelling over the mesh (same topology, moved vertices).
TriangleMesh wave(const TriangleMesh& rest, int frame) {
  TriangleMesh moved = rest;
  const float phase = 0.3f * static_cast<float>(frame);
  for (Vec3f& p : moved.positions) {
    const float s = 1.0f + 0.15f * std::sin(4.0f * p.x + phase) * std::cos(3.0f * p.y - phase);
    p = p * s;
  }
  return moved;
}

// Every triangle with its own vertices, flying outward along its centroid
// direction: refit's worst case (boxes grow and overlap as the pieces separate).
TriangleMesh unshared(const TriangleMesh& mesh) {
  TriangleMesh soup;
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    const TriangleVertices tri = mesh.vertices(i);
    const auto base = static_cast<std::uint32_t>(soup.positions.size());
    soup.positions.insert(soup.positions.end(), {tri.v0, tri.v1, tri.v2});
    soup.indices.push_back({base, base + 1, base + 2});
  }
  return soup;
}

TriangleMesh explode(const TriangleMesh& soup, int frame) {
  TriangleMesh moved = soup;
  for (std::size_t i = 0; i < soup.triangle_count(); ++i) {
    const auto& tri = soup.indices[i];
    const Vec3f centroid = (soup.positions[tri[0]] + soup.positions[tri[1]] + soup.positions[tri[2]]) / 3.0f;
    const float speed = 0.5f + 0.5f * static_cast<float>(i % 7) / 7.0f;
    const Vec3f offset = centroid * (speed * 0.05f * static_cast<float>(frame));
    for (const std::uint32_t v : tri) moved.positions[v] += offset;
  }
  return moved;
}

std::vector<Ray> random_rays(const Aabb& box, std::size_t count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const Vec3f center = box.center();
  const float radius = length(box.extent());
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3f from = center + normalize(Vec3f(unit(rng), unit(rng), unit(rng))) * radius;
    const Vec3f to = center + Vec3f(unit(rng), unit(rng), unit(rng)) * (0.4f * radius);
    rays.push_back(make_ray(from, to - from));
  }
  return rays;
}

void expect_same_hits(const std::vector<Hit>& hits, const std::vector<Hit>& expected, const std::string& what) {
  std::size_t differ = 0;
  for (std::size_t i = 0; i < hits.size(); ++i)
    differ += !(hits[i].prim == expected[i].prim && hits[i].t == expected[i].t && hits[i].u == expected[i].u &&
                hits[i].v == expected[i].v);
  EXPECT_EQ(differ, 0u) << what;
}

#ifdef RTACCEL_TEST_UNDER_SANITIZER
constexpr std::size_t kRaysPerFrame = 200;
#else
constexpr std::size_t kRaysPerFrame = 800;
#endif

class RefitAccel : public ::testing::TestWithParam<std::string> {};

TEST_P(RefitAccel, EveryFrameMatchesNaive) {
  const TriangleMesh rest = gen::displaced_sphere(20);  // 8,000 triangles
  const TriangleMesh soup = unshared(rest);
  for (const bool exploding : {false, true}) {
    const TriangleMesh& first = exploding ? soup : rest;
    auto accel = test::build(first, GetParam(), 2);
    ASSERT_TRUE(accel->can_refit());
    const double built_cost = accel->stats().sah_cost;
    for (int frame = 1; frame <= 8; ++frame) {
      const TriangleMesh moved = exploding ? explode(soup, frame) : wave(rest, frame);
      ASSERT_TRUE(accel->refit(moved));
      const auto naive = test::build(moved, "naive");
      const std::vector<Ray> rays = random_rays(moved.bounds(), kRaysPerFrame, 100 + frame);
      expect_same_hits(test::trace_closest(*accel, rays), test::trace_closest(*naive, rays),
                       GetParam() + (exploding ? " explode" : " wave") + " frame " + std::to_string(frame));
      EXPECT_EQ(test::trace_any(*accel, rays), test::trace_any(*naive, rays));
    }
    const AccelStats stats = accel->stats();
    EXPECT_EQ(stats.refits, 8u);
    EXPECT_EQ(stats.sah_cost_at_build, built_cost);
    if (exploding && GetParam() != "naive") {
      EXPECT_GT(stats.sah_cost, stats.sah_cost_at_build);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Accels, RefitAccel,
                         ::testing::Values("bvh-median", "bvh-sah", "bvh-sweep", "bvh4", "bvh8", "naive"),
                         test::accel_param_name);

TEST(Refit, LargeMeshRefitsInParallelLikeSerially) {
  const TriangleMesh rest = gen::displaced_sphere(60);  // 72,000 triangles: above the parallel threshold
  const TriangleMesh moved = wave(rest, 5);
  const auto serial = test::build(rest, "bvh8", 1);
  const auto parallel = test::build(rest, "bvh8", 2);
  ASSERT_TRUE(serial->refit(moved));
  ASSERT_TRUE(parallel->refit(moved));
  EXPECT_EQ(serial->stats().sah_cost, parallel->stats().sah_cost);
  const std::vector<Ray> rays = random_rays(moved.bounds(), 4000, 9);
  const auto naive = test::build(moved, "naive");
  expect_same_hits(test::trace_closest(*parallel, rays), test::trace_closest(*naive, rays), "parallel refit");
}

TEST(Refit, KeepsTheNodePadOfAFreshBuild) {
  // A refit to the positions the tree was built on gives back the built boxes exactly.
  const TriangleMesh rest = gen::displaced_sphere(16);
  BuildOptions options;
  bvh::Bvh2 built = bvh::BinnedSahBuilder(options).build(rest);
  bvh::Bvh2 refitted = built;
  bvh::refit(refitted, wave(rest, 3), 1);
  bvh::refit(refitted, rest, 1);
  ASSERT_EQ(built.nodes.size(), refitted.nodes.size());
  for (std::size_t i = 0; i < built.nodes.size(); ++i) {
    EXPECT_EQ(built.nodes[i].bounds_min, refitted.nodes[i].bounds_min) << i;
    EXPECT_EQ(built.nodes[i].bounds_max, refitted.nodes[i].bounds_max) << i;
  }
  auto wide_built = bvh::collapse_to_wide<8>(built);
  auto wide_refitted = wide_built;
  bvh::refit(wide_refitted, wave(rest, 3), 2);
  bvh::refit(wide_refitted, rest, 2);
  ASSERT_EQ(wide_built.blocks.size(), wide_refitted.blocks.size());
  EXPECT_EQ(0, std::memcmp(wide_built.blocks.data(), wide_refitted.blocks.data(),
                           wide_built.blocks.size() * sizeof(wide_built.blocks[0])));
}

TEST(Refit, RefusesWhatItCannotRefitAndChangesNothing) {
  const TriangleMesh rest = gen::displaced_sphere(10);
  for (const std::string name : {"bvh-sbvh", "grid"}) {
    auto accel = test::build(rest, name);
    EXPECT_FALSE(accel->can_refit()) << name;
    EXPECT_FALSE(accel->refit(wave(rest, 1))) << name;
  }
  const std::vector<Ray> rays = random_rays(rest.bounds(), 2000, 5);
  for (const std::string name : {"bvh-sah", "bvh8"}) {
    auto accel = test::build(rest, name);
    const std::vector<Hit> before = test::trace_closest(*accel, rays);
    // A triangle that became degenerate must leave the structure: rebuild.
    TriangleMesh collapsed = rest;
    collapsed.positions[collapsed.indices[5][1]] = collapsed.positions[collapsed.indices[5][0]];
    EXPECT_FALSE(accel->refit(collapsed)) << name;
    // Another triangle count.
    TriangleMesh fewer = rest;
    fewer.indices.pop_back();
    EXPECT_FALSE(accel->refit(fewer)) << name;
    // A NaN vertex makes triangles invalid: also a rebuild.
    TriangleMesh poisoned = rest;
    poisoned.positions[0].x = std::nanf("");
    EXPECT_FALSE(accel->refit(poisoned)) << name;
    expect_same_hits(test::trace_closest(*accel, rays), before, name + " after refused refits");
    EXPECT_EQ(accel->stats().refits, 0u);
  }
}

}  // namespace
}  // namespace rtaccel
