// Closed-form scenes where the right answer is known without any structure,
// run against every registered accelerator.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_support.hpp"

namespace rtaccel {
namespace {

using test::build;
using test::make_ray;
using test::trace_any;
using test::trace_closest;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

class HandBuilt : public ::testing::TestWithParam<std::string> {};

// A 10 x 10 floor of unit squares at z = 0 and a second layer at z = 2.
TriangleMesh make_two_floors() {
  TriangleMesh mesh;
  for (int layer = 0; layer < 2; ++layer)
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x)
        test::add_square_z(mesh, float(x), float(y), float(x + 1), float(y + 1), layer * 2.0f);
  return mesh;
}

TEST_P(HandBuilt, AxisParallelRaysHitTheNearestLayer) {
  const TriangleMesh mesh = make_two_floors();
  auto accel = build(mesh, GetParam());
  std::vector<Ray> rays;
  for (int i = 0; i < 10; ++i) {
    const float x = 0.3f + float(i), y = 0.6f + float(9 - i);
    rays.push_back(make_ray({x, y, 5}, {0, 0, -1}));   // from above: hits z = 2 at t = 3
    rays.push_back(make_ray({x, y, -3}, {0, 0, 2}));   // from below: hits z = 0 at t = 1.5
    rays.push_back(make_ray({x, y, 1}, {0, 0, -1}));   // between layers, down: z = 0 at t = 1
    rays.push_back(make_ray({x, y, 5}, {0, 0, 1}));    // above, pointing away: miss
    rays.push_back(make_ray({-1, y, 1}, {1, 0, 0}));   // horizontal between the layers: miss
  }
  const auto hits = trace_closest(*accel, rays);
  for (std::size_t i = 0; i < rays.size(); i += 5) {
    EXPECT_FLOAT_EQ(hits[i].t, 3.0f);
    EXPECT_GE(hits[i].prim, 200u);  // second layer's triangles come after the first's
    EXPECT_FLOAT_EQ(hits[i + 1].t, 1.5f);
    EXPECT_LT(hits[i + 1].prim, 200u);
    EXPECT_FLOAT_EQ(hits[i + 2].t, 1.0f);
    EXPECT_FALSE(hits[i + 3].is_hit());
    EXPECT_FALSE(hits[i + 4].is_hit());
  }
  // The hit triangle really lies under the ray: reconstruct the point from u, v.
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].is_hit()) continue;
    const auto& tri = mesh.indices[hits[i].prim];
    const Vec3f p = mesh.positions[tri[0]] * (1 - hits[i].u - hits[i].v) + mesh.positions[tri[1]] * hits[i].u +
                    mesh.positions[tri[2]] * hits[i].v;
    const Vec3f expected = rays[i].org + rays[i].dir * hits[i].t;
    EXPECT_NEAR(p.x, expected.x, 1e-5);
    EXPECT_NEAR(p.y, expected.y, 1e-5);
    EXPECT_NEAR(p.z, expected.z, 1e-5);
  }
}

TEST_P(HandBuilt, RaysFromInsideAClosedCubeHitItsWalls) {
  const TriangleMesh mesh = test::make_cube(-1, 1);
  auto accel = build(mesh, GetParam());
  const std::vector<Ray> rays = {
      make_ray({0, 0, 0}, {1, 0, 0}),       make_ray({0, 0, 0}, {0, -1, 0}),     make_ray({0, 0, 0}, {0, 0, 0.5f}),
      make_ray({0.5f, 0.2f, -0.3f}, {-1, 0, 0}), make_ray({0, 0, 0}, {1, 1, 1}), make_ray({0.9f, 0.9f, 0.9f}, {0.3f, 0.2f, 0.1f}),
  };
  const auto hits = trace_closest(*accel, rays);
  EXPECT_FLOAT_EQ(hits[0].t, 1.0f);
  EXPECT_FLOAT_EQ(hits[1].t, 1.0f);
  EXPECT_FLOAT_EQ(hits[2].t, 2.0f);
  EXPECT_FLOAT_EQ(hits[3].t, 1.5f);
  EXPECT_FLOAT_EQ(hits[4].t, 1.0f);  // through the corner: the cube's vertex, shared by three faces
  EXPECT_NEAR(hits[5].t, 0.1f / 0.3f, 1e-5f);
  for (const Hit& hit : hits) EXPECT_TRUE(hit.is_hit());
  const auto occluded = trace_any(*accel, rays);
  for (auto o : occluded) EXPECT_EQ(o, 1);
}

TEST_P(HandBuilt, RayInTheTrianglePlaneMisses) {
  TriangleMesh mesh;
  test::add_square_z(mesh, 0, 0, 1, 1, 0);
  auto accel = build(mesh, GetParam());
  const std::vector<Ray> rays = {make_ray({-1, 0.5f, 0}, {1, 0, 0}), make_ray({0.5f, -1, 0}, {0, 1, 0}),
                                 make_ray({-1, -1, 0}, {1, 1, 0})};
  for (const Hit& hit : trace_closest(*accel, rays)) EXPECT_FALSE(hit.is_hit());
  for (auto o : trace_any(*accel, rays)) EXPECT_EQ(o, 0);
}

TEST_P(HandBuilt, RayThroughASharedEdgeHitsOneOfItsTriangles) {
  TriangleMesh mesh;
  test::add_square_z(mesh, 0, 0, 1, 1, 0);  // diagonal edge from (0,0) to (1,1)
  auto accel = build(mesh, GetParam());
  std::vector<Ray> rays;
  for (int i = 1; i < 8; ++i) {
    const float s = float(i) / 8.0f;  // exactly representable points on the diagonal
    rays.push_back(make_ray({s, s, 1}, {0, 0, -1}));
  }
  rays.push_back(make_ray({1, 0, 1}, {0, 0, -1}));  // the corner shared by both triangles
  const auto hits = trace_closest(*accel, rays);
  for (const Hit& hit : hits) {
    EXPECT_TRUE(hit.is_hit());
    EXPECT_FLOAT_EQ(hit.t, 1.0f);
    EXPECT_LT(hit.prim, 2u);
  }
}

TEST_P(HandBuilt, NaNAndEmptyIntervalRaysMiss) {
  const TriangleMesh mesh = test::make_cube(-1, 1);
  auto accel = build(mesh, GetParam());
  const std::vector<Ray> rays = {
      make_ray({kNaN, 0, 0}, {1, 0, 0}), make_ray({0, 0, 0}, {1, kNaN, 0}),
      make_ray({0, 0, 0}, {1, 0, 0}, kNaN, kInf), make_ray({0, 0, 0}, {1, 0, 0}, 0, kNaN),
      make_ray({0, 0, 0}, {1, 0, 0}, 3, 2),  // tmin > tmax
      make_ray({0, 0, 0}, {0, 0, 0}),        // zero direction
  };
  for (const Hit& hit : trace_closest(*accel, rays)) {
    EXPECT_FALSE(hit.is_hit());
    EXPECT_EQ(hit.t, kInf);
    EXPECT_EQ(hit.u, 0.0f);
    EXPECT_EQ(hit.v, 0.0f);
  }
  for (auto o : trace_any(*accel, rays)) EXPECT_EQ(o, 0);
}

TEST_P(HandBuilt, IntervalBoundsAreInclusiveAndRespected) {
  TriangleMesh mesh;
  test::add_square_z(mesh, 0, 0, 1, 1, 0);
  auto accel = build(mesh, GetParam());
  const std::vector<Ray> rays = {
      make_ray({0.3f, 0.6f, 2}, {0, 0, -1}, 0, 1.5f),  // ends before the plane
      make_ray({0.3f, 0.6f, 2}, {0, 0, -1}, 2.5f),     // starts after it
      make_ray({0.3f, 0.6f, 2}, {0, 0, -1}, 2, 2),     // exactly at t = 2
      make_ray({0.3f, 0.6f, 2}, {0, 0, -1}, 0, 2),
  };
  const auto hits = trace_closest(*accel, rays);
  EXPECT_FALSE(hits[0].is_hit());
  EXPECT_FALSE(hits[1].is_hit());
  EXPECT_FLOAT_EQ(hits[2].t, 2.0f);
  EXPECT_FLOAT_EQ(hits[3].t, 2.0f);
  EXPECT_EQ(trace_any(*accel, rays), (std::vector<std::uint8_t>{0, 0, 1, 1}));
}

TEST_P(HandBuilt, EmptyMeshMissesEverything) {
  TriangleMesh mesh;
  auto accel = build(mesh, GetParam());
  const std::vector<Ray> rays = {make_ray({0, 0, 0}, {1, 0, 0}), make_ray({0, 0, 0}, {0, 0, 0})};
  for (const Hit& hit : trace_closest(*accel, rays)) EXPECT_FALSE(hit.is_hit());
  for (auto o : trace_any(*accel, rays)) EXPECT_EQ(o, 0);
  EXPECT_EQ(accel->stats().valid_triangles, 0u);
  // An empty batch is fine too.
  accel->intersect({}, {});
}

TEST_P(HandBuilt, OneTriangleGivesClosedFormBarycentrics) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {4, 0, 0}, {0, 2, 0}};
  mesh.indices = {{0, 1, 2}};
  auto accel = build(mesh, GetParam());
  const auto hits = trace_closest(*accel, {make_ray({1, 0.5f, -3}, {0, 0, 1}), make_ray({3, 1.5f, -3}, {0, 0, 1})});
  ASSERT_TRUE(hits[0].is_hit());
  EXPECT_EQ(hits[0].prim, 0u);
  EXPECT_FLOAT_EQ(hits[0].t, 3.0f);
  EXPECT_FLOAT_EQ(hits[0].u, 0.25f);
  EXPECT_FLOAT_EQ(hits[0].v, 0.25f);
  EXPECT_FALSE(hits[1].is_hit());  // u + v = 1.5
}

TEST_P(HandBuilt, FlaggedTrianglesAreNeverHitAndIndicesStayStable) {
  TriangleMesh mesh;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {nan, nan, nan}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  mesh.indices = {
      {0, 1, 3},  // degenerate (collinear), lies on the ray paths below
      {0, 0, 0},  // degenerate (a point)
      {0, 4, 1},  // NaN vertex
      {0, 1, 77}, // index out of range
      {0, 1, 2},  // valid, z = 0
      {5, 6, 7},  // valid, z = 1
  };
  auto accel = build(mesh, GetParam());
  EXPECT_EQ(accel->stats().valid_triangles, 2u);
  EXPECT_EQ(accel->stats().triangles, 6u);
  const auto hits = trace_closest(*accel, {make_ray({0.2f, 0.2f, -1}, {0, 0, 1}), make_ray({0.2f, 0.2f, 2}, {0, 0, -1}),
                                           make_ray({0.5f, -1, 0}, {0, 1, 0})});
  EXPECT_EQ(hits[0].prim, 4u);
  EXPECT_FLOAT_EQ(hits[0].t, 1.0f);
  EXPECT_EQ(hits[1].prim, 5u);
  EXPECT_FLOAT_EQ(hits[1].t, 1.0f);
  EXPECT_FALSE(hits[2].is_hit());  // would graze the degenerate sliver at z = 0
}

TEST_P(HandBuilt, ManyCoincidentTrianglesBuildAndTrace) {
  // Every centroid at one point: the builders cannot split by position.
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int i = 0; i < 5000; ++i) mesh.indices.push_back({0, 1, 2});
  auto accel = build(mesh, GetParam());
  const AccelStats stats = accel->stats();
  EXPECT_LE(stats.max_depth, 64u);
  const auto hits = trace_closest(*accel, {make_ray({0.2f, 0.2f, 1}, {0, 0, -1})});
  EXPECT_TRUE(hits[0].is_hit());
  EXPECT_FLOAT_EQ(hits[0].t, 1.0f);
}

TEST_P(HandBuilt, MismatchedBatchSizesAreRejected) {
  const TriangleMesh mesh = test::make_cube(-1, 1);
  auto accel = build(mesh, GetParam());
  std::vector<Ray> rays(3);
  std::vector<Hit> hits(2);
  EXPECT_THROW(accel->intersect(rays, hits), std::invalid_argument);
}

TEST_P(HandBuilt, CountingVariantGivesTheSameHitsAndPlausibleCosts) {
  const TriangleMesh mesh = make_two_floors();
  auto accel = build(mesh, GetParam());
  std::vector<Ray> rays;
  for (int i = 0; i < 50; ++i) rays.push_back(make_ray({0.1f + float(i) * 0.19f, 5.05f, 5}, {0.01f, 0.0f, -1}));
  rays.push_back(make_ray({-5, -5, -5}, {-1, 0, 0}));  // misses the scene box
  std::vector<Hit> hits(rays.size());
  std::vector<RayCost> costs(rays.size());
  accel->intersect_counting(rays, hits, costs);
  const auto plain = trace_closest(*accel, rays);
  for (std::size_t i = 0; i + 1 < rays.size(); ++i) {
    EXPECT_EQ(hits[i].t, plain[i].t);
    EXPECT_EQ(hits[i].prim, plain[i].prim);
    // A hit needs at least one triangle test, and never more than the mesh holds.
    EXPECT_GE(costs[i].triangles_tested, 1u);
    EXPECT_LE(costs[i].triangles_tested, GetParam() == "grid" ? 4 * mesh.triangle_count() : mesh.triangle_count());
  }
  EXPECT_EQ(costs.back().triangles_tested, GetParam() == "naive" ? mesh.triangle_count() : 0u);
  if (GetParam() != "naive") {
    EXPECT_LE(costs.back().nodes_visited, 1u);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryAccelerator, HandBuilt, ::testing::ValuesIn(accelerator_names()),
                         test::accel_param_name);

TEST(MakeAccelerator, RejectsUnknownNamesAndBadOptions) {
  TriangleMesh mesh = test::make_cube(0, 1);
  BuildOptions options;
  options.accel = "kd-tree";
  EXPECT_THROW(make_accelerator(mesh, options), InvalidOptions);
  options.accel = "bvh-sah";
  options.sah_bins = 1;
  EXPECT_THROW(make_accelerator(mesh, options), InvalidOptions);
  options.sah_bins = 16;
  options.max_depth = 65;
  EXPECT_THROW(make_accelerator(mesh, options), InvalidOptions);
  options.max_depth = 64;
  options.max_leaf_size = 0;
  EXPECT_THROW(make_accelerator(mesh, options), InvalidOptions);
  options.max_leaf_size = 4;
  options.sah_triangle_cost = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(make_accelerator(mesh, options), InvalidOptions);
}

}  // namespace
}  // namespace rtaccel
