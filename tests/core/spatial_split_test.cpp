// The spatial-split builder (bvh-sbvh): triangle clipping against closed-form
// answers and sampled points, the reference budget, equality with bvh-sah
// when spatial splits are off, a lower SAH cost where object splits overlap,
// coverage of every triangle by its leaves' boxes, and agreement with naive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/spatial_split_builder.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "test_support.hpp"

namespace rtaccel::bvh {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

bool contains(const Aabb& box, Vec3f p) {
  return box.min.x <= p.x && p.x <= box.max.x && box.min.y <= p.y && p.y <= box.max.y && box.min.z <= p.z &&
         p.z <= box.max.z;
}

// Small triangles scattered through the unit cube, and through them long thin
// slivers along the cube's main diagonal (a few per hundred triangles). Each
// sliver's box is most of the cube and nearly empty, so every object split
// has a child holding slivers and spanning nearly everything: the case
// spatial splits are for (Stich et al. 2009, Figure 1).
TriangleMesh sliver_scene(std::size_t small, std::size_t slivers, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  TriangleMesh mesh;
  const auto add = [&](Vec3f a, Vec3f b, Vec3f c) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), {a, b, c});
    mesh.indices.push_back({base, base + 1, base + 2});
  };
  for (std::size_t i = 0; i < slivers; ++i) {
    const float length = 0.5f + 0.2f * unit(rng);
    const Vec3f a(unit(rng) * (1 - length), unit(rng) * (1 - length), unit(rng) * (1 - length));
    const Vec3f along(length * (0.9f + 0.2f * unit(rng)), length * (0.9f + 0.2f * unit(rng)), length);
    add(a, a + along, a + along * 0.5f + Vec3f(0.002f * unit(rng), -0.002f * unit(rng), 0.001f));
  }
  for (std::size_t i = 0; i < small; ++i) {
    const Vec3f a(unit(rng), unit(rng), unit(rng));
    const auto offset = [&] { return Vec3f(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f) * 0.02f; };
    add(a, a + offset(), a + offset());
  }
  return mesh;
}

Bvh2 build_sbvh(const TriangleMesh& mesh, float budget, unsigned threads = 1) {
  BuildOptions options;
  options.spatial_split_budget = budget;
  options.threads = threads;
  return SpatialSplitBuilder(options).build(mesh);
}

// --- Clipping -------------------------------------------------------------

TEST(SpatialSplitClipping, RightTriangleAgainstClosedForm) {
  // x in [1, 2] of the triangle (0,0,0) (4,0,0) (0,4,0) is the quadrilateral
  // (1,0) (2,0) (2,2) (1,3): its box is [1,2] x [0,3] x {0}. Crossing points
  // may be rounded outward by a few ulps, never inward.
  const TriangleVertices triangle{{0, 0, 0}, {4, 0, 0}, {0, 4, 0}};
  const Aabb box = clip_triangle_to_slab(triangle, 0, 1.0f, 2.0f);
  EXPECT_EQ(box.min.x, 1.0f);
  EXPECT_EQ(box.max.x, 2.0f);
  EXPECT_EQ(box.min.y, 0.0f);  // a vertex-free side: the edge y = 0 pins it exactly
  EXPECT_GE(box.max.y, 3.0f);
  EXPECT_LE(box.max.y, 3.0f * (1 + 0x1p-21f));  // four ulps
  EXPECT_EQ(box.min.z, 0.0f);
  EXPECT_EQ(box.max.z, 0.0f);  // the triangle's plane z = 0 is exact
}

TEST(SpatialSplitClipping, SlabOutsideInfiniteAndFlat) {
  const TriangleVertices triangle{{0, 0, 0}, {4, 0, 1}, {0, 4, 2}};
  EXPECT_TRUE(clip_triangle_to_slab(triangle, 0, 4.5f, 5.0f).is_empty());
  EXPECT_TRUE(clip_triangle_to_slab(triangle, 2, -3.0f, -0.5f).is_empty());
  // An unbounded slab gives the triangle's own box, exactly.
  const Aabb whole = clip_triangle_to_slab(triangle, 1, -kInf, kInf);
  EXPECT_EQ(whole.min, Vec3f(0, 0, 0));
  EXPECT_EQ(whole.max, Vec3f(4, 4, 2));
  // Touching the slab at one vertex: just that point.
  const Aabb corner = clip_triangle_to_slab(triangle, 0, 4.0f, 9.0f);
  EXPECT_EQ(corner.min, Vec3f(4, 0, 1));
  EXPECT_EQ(corner.max, Vec3f(4, 0, 1));
  // A triangle flat on the split axis is wholly in or wholly out.
  const TriangleVertices flat{{0, 0, 3}, {1, 0, 3}, {0, 1, 3}};
  EXPECT_EQ(clip_triangle_to_slab(flat, 2, 3.0f, 3.0f).max, Vec3f(1, 1, 3));
  EXPECT_TRUE(clip_triangle_to_slab(flat, 2, 3.5f, 4.0f).is_empty());
  // Half-spaces: z <= 1 of a triangle spanning z in [0, 2].
  const Aabb lower = clip_triangle_to_slab(triangle, 2, -kInf, 1.0f);
  EXPECT_EQ(lower.max.z, 1.0f);
  EXPECT_EQ(lower.min, Vec3f(0, 0, 0));
  EXPECT_EQ(lower.max.x, 4.0f);                    // vertex (4,0,1) lies on the plane
  EXPECT_NEAR(lower.max.y, 2.0f, 2e-6f);            // edge (0,0,0)-(0,4,2) crosses z = 1 at y = 2
  EXPECT_GE(lower.max.y, 2.0f);
}

// Points sampled on random triangles of every scale (in double, so nearly
// exact) that fall in the slab must lie in the clipped box.
TEST(SpatialSplitClipping, ContainsSampledPointsAtEveryScale) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const float scale : {1e-30f, 1e-3f, 1.0f, 3e4f, 1e30f, 3e38f}) {
    for (int trial = 0; trial < 200; ++trial) {
      Vec3f v[3];
      for (Vec3f& p : v)
        p = Vec3f(float((unit(rng) * 2 - 1) * scale), float((unit(rng) * 2 - 1) * scale),
                  float((unit(rng) * 2 - 1) * scale));
      const TriangleVertices triangle{v[0], v[1], v[2]};
      const int axis = trial % 3;
      float lo = float((unit(rng) * 2 - 1) * scale), hi = float((unit(rng) * 2 - 1) * scale);
      if (lo > hi) std::swap(lo, hi);
      const Aabb box = clip_triangle_to_slab(triangle, axis, lo, hi);
      EXPECT_TRUE(box.is_empty() || (box.min[axis] >= lo && box.max[axis] <= hi));
      // The double sample can stray from the exact triangle by ~1e-16 of its
      // size; a clipping error worth finding is a float ulp, ~1e-7.
      const double tolerance = 0x1p-40 * double(scale);
      for (int sample = 0; sample < 64; ++sample) {
        double a = unit(rng), b = unit(rng);
        if (a + b > 1) a = 1 - a, b = 1 - b;
        double p[3];
        for (int k = 0; k < 3; ++k) p[k] = double(v[0][k]) + a * (double(v[1][k]) - v[0][k]) + b * (double(v[2][k]) - v[0][k]);
        if (!(p[axis] >= lo && p[axis] <= hi)) continue;
        ASSERT_FALSE(box.is_empty()) << "scale " << scale << " trial " << trial;
        for (int k = 0; k < 3; ++k) {
          EXPECT_GE(p[k] + tolerance, double(box.min[k])) << "scale " << scale << " trial " << trial;
          EXPECT_LE(p[k] - tolerance, double(box.max[k])) << "scale " << scale << " trial " << trial;
        }
      }
    }
  }
}

// --- The tree ---------------------------------------------------------------

TEST(SpatialSplit, ReferencesStayWithinBudget) {
  const std::vector<TriangleMesh> meshes = {sliver_scene(3000, 100, 1), gen::clustered_triangles(5000, 2),
                                            gen::uniform_triangles(5000, 3)};
  for (const TriangleMesh& mesh : meshes) {
    const std::size_t triangles = mesh.validate().valid;
    for (const float budget : {0.0f, 0.05f, 0.25f, 1.0f, 4.0f}) {
      const Bvh2 bvh = build_sbvh(mesh, budget);
      EXPECT_LE(double(bvh.triangle_ids.size()), (1.0 + double(budget)) * double(triangles)) << "budget " << budget;
      EXPECT_GE(bvh.triangle_ids.size(), triangles);
      if (budget == 0.0f) {
        EXPECT_EQ(bvh.triangle_ids.size(), triangles);
      }
    }
  }
  // The slivers do get split: the budget is used, not just respected.
  EXPECT_GT(build_sbvh(meshes[0], 0.25f).triangle_ids.size(), 3100u * 21 / 20);
}

TEST(SpatialSplit, NoBudgetGivesTheBinnedSahTree) {
  for (const unsigned bins : {8u, 16u, 32u}) {
    BuildOptions options;
    options.spatial_split_budget = 0.0f;
    options.sah_bins = bins;
    options.sah_max_leaf_size = bins == 8 ? 3 : 8;
    options.sah_traversal_cost = bins == 32 ? 0.5f : 1.0f;
    for (const TriangleMesh& mesh : {gen::clustered_triangles(8000, 4), sliver_scene(2000, 60, 5)}) {
      const Bvh2 sbvh = SpatialSplitBuilder(options).build(mesh);
      const Bvh2 sah = BinnedSahBuilder(options).build(mesh);
      ASSERT_EQ(sbvh.nodes.size(), sah.nodes.size()) << "bins " << bins;
      EXPECT_EQ(0, std::memcmp(sbvh.nodes.data(), sah.nodes.data(), sah.nodes.size() * sizeof(Bvh2Node)));
      EXPECT_EQ(sbvh.triangle_ids, sah.triangle_ids);
    }
  }
}

// Each leaf within its parent, each triangle at most once per leaf, every
// valid triangle in some leaf, leaves within the size bound.
void check_structure(const Bvh2& bvh, const TriangleMesh& mesh, std::size_t max_leaf) {
  ASSERT_FALSE(bvh.nodes.empty());
  std::vector<std::uint8_t> seen(mesh.triangle_count(), 0);
  std::vector<std::uint32_t> pending{0};
  std::size_t reached = 0;
  while (!pending.empty()) {
    const Bvh2Node& node = bvh.nodes.at(pending.back());
    pending.pop_back();
    ++reached;
    if (node.is_leaf()) {
      EXPECT_LE(node.triangle_count, max_leaf);
      std::vector<std::uint32_t> ids(bvh.triangle_ids.begin() + node.first_index,
                                     bvh.triangle_ids.begin() + node.first_index + node.triangle_count);
      std::sort(ids.begin(), ids.end());
      EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << "a triangle twice in one leaf";
      for (std::uint32_t id : ids) seen.at(id) = 1;
      continue;
    }
    for (std::uint32_t child : {node.first_index, node.first_index + 1}) {
      const Aabb inner = bvh.nodes.at(child).bounds(), outer = node.bounds();
      EXPECT_TRUE(contains(outer, inner.min) && contains(outer, inner.max));
      pending.push_back(child);
    }
  }
  EXPECT_EQ(reached, bvh.nodes.size());
  const MeshValidation validation = mesh.validate();
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i)
    EXPECT_EQ(seen[i] != 0, validation.flags[i] == TriangleFlag::valid) << "triangle " << i;
}

// The invariant spatial splits must keep: every point of a triangle lies in
// the box of some leaf that holds the triangle.
void check_coverage(const Bvh2& bvh, const TriangleMesh& mesh, std::uint32_t seed) {
  std::vector<std::vector<std::uint32_t>> leaves_of(mesh.triangle_count());
  for (std::uint32_t i = 0; i < bvh.nodes.size(); ++i) {
    const Bvh2Node& node = bvh.nodes[i];
    if (!node.is_leaf()) continue;
    for (std::uint32_t k = node.first_index; k < node.first_index + node.triangle_count; ++k)
      leaves_of[bvh.triangle_ids[k]].push_back(i);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::size_t uncovered = 0;
  for (std::uint32_t id = 0; id < mesh.triangle_count(); ++id) {
    const TriangleVertices t = mesh.vertices(id);
    for (int sample = 0; sample < 32; ++sample) {
      double a = unit(rng), b = unit(rng);
      if (a + b > 1) a = 1 - a, b = 1 - b;
      if (sample < 3) a = sample == 1, b = sample == 2;  // the vertices themselves
      Vec3f p;
      for (int k = 0; k < 3; ++k)
        p[k] = float(double(t.v0[k]) + a * (double(t.v1[k]) - t.v0[k]) + b * (double(t.v2[k]) - t.v0[k]));
      const bool covered = std::any_of(leaves_of[id].begin(), leaves_of[id].end(),
                                       [&](std::uint32_t leaf) { return contains(bvh.nodes[leaf].bounds(), p); });
      uncovered += covered ? 0 : 1;
    }
  }
  EXPECT_EQ(uncovered, 0u);
}

TEST(SpatialSplit, LeavesCoverEveryTriangle) {
  for (const float budget : {0.25f, 4.0f}) {
    const TriangleMesh slivers = sliver_scene(2000, 100, 6);
    const Bvh2 bvh = build_sbvh(slivers, budget);
    check_structure(bvh, slivers, 8);
    check_coverage(bvh, slivers, 11);
    const TriangleMesh clustered = gen::clustered_triangles(4000, 7);
    const Bvh2 clustered_bvh = build_sbvh(clustered, budget);
    check_structure(clustered_bvh, clustered, 8);
    check_coverage(clustered_bvh, clustered, 12);
  }
}

TEST(SpatialSplit, SameTreeForEveryThreadCount) {
  const TriangleMesh mesh = sliver_scene(12000, 300, 8);
  const Bvh2 serial = build_sbvh(mesh, 0.5f, 1);
  for (const unsigned threads : {2u, 0u}) {
    const Bvh2 parallel = build_sbvh(mesh, 0.5f, threads);
    ASSERT_EQ(parallel.nodes.size(), serial.nodes.size());
    EXPECT_EQ(0, std::memcmp(parallel.nodes.data(), serial.nodes.data(), serial.nodes.size() * sizeof(Bvh2Node)));
    EXPECT_EQ(parallel.triangle_ids, serial.triangle_ids);
  }
}

// --- Against bvh-sah and naive --------------------------------------------

TEST(SpatialSplit, LowerSahCostAndSameHitsOnSlivers) {
  const TriangleMesh mesh = sliver_scene(5000, 200, 9);
  BuildOptions options;
  options.threads = 1;
  options.accel = "bvh-sah";
  const auto sah = make_accelerator(mesh, options);
  options.accel = "bvh-sbvh";
  const auto sbvh = make_accelerator(mesh, options);
  options.accel = "naive";
  const auto naive = make_accelerator(mesh, options);
  const AccelStats stats = sbvh->stats();
  EXPECT_LT(stats.sah_cost, 0.6 * sah->stats().sah_cost);
  EXPECT_EQ(stats.valid_triangles, 5200u);
  EXPECT_GT(stats.references_per_triangle, 1.0);
  EXPECT_LE(stats.references_per_triangle, 1.25);

  std::mt19937 rng(10);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<Ray> rays;
  for (int i = 0; i < 6000; ++i) {
    const Vec3f target(unit(rng), unit(rng), unit(rng));
    Vec3f org(unit(rng) * 3 - 1, unit(rng) * 3 - 1, unit(rng) * 3 - 1);
    if (i % 4 == 0) org = target + Vec3f(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f) * 0.01f;  // start inside
    const float tmax = i % 5 == 0 ? unit(rng) : kInf;
    rays.push_back(test::make_ray(org, target - org, 0.0f, tmax));
  }
  const std::vector<Hit> expected = test::trace_closest(*naive, rays), got = test::trace_closest(*sbvh, rays);
  std::size_t hits = 0, mismatches = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    hits += expected[i].is_hit() ? 1 : 0;
    mismatches += std::memcmp(&expected[i], &got[i], sizeof(Hit)) == 0 ? 0 : 1;
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(hits, rays.size() / 10);  // the rays do meet the slivers
  EXPECT_EQ(test::trace_any(*naive, rays), test::trace_any(*sbvh, rays));
}

TEST(SpatialSplit, StatsCountDistinctTriangles) {
  TriangleMesh mesh = sliver_scene(900, 100, 12);
  mesh.indices.push_back({0, 0, 1});  // degenerate: not held
  BuildOptions options;
  options.accel = "bvh-sbvh";
  options.spatial_split_budget = 1.0f;
  const AccelStats stats = make_accelerator(mesh, options)->stats();
  EXPECT_EQ(stats.triangles, 1001u);
  EXPECT_EQ(stats.valid_triangles, 1000u);
  EXPECT_DOUBLE_EQ(stats.references_per_triangle, double(stats.index_bytes / sizeof(std::uint32_t)) / 1000.0);
  options.accel = "bvh-sah";
  EXPECT_EQ(make_accelerator(mesh, options)->stats().references_per_triangle, 1.0);
}

}  // namespace
}  // namespace rtaccel::bvh
