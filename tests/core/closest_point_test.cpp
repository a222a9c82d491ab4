// Closest-point queries against a brute force over every triangle (the same
// point-triangle routine is not reused: the brute force projects onto the
// plane and clamps to the edges on its own), on closed and open meshes,
// with points inside, outside, far away and on the surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "closest_point/closest_point_includes.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/closest_point.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

struct D3 {
  double x, y, z;
};
D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 scaled(D3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
D3 d3(Vec3f v) { return {v.x, v.y, v.z}; }

D3 closest_on_segment(D3 p, D3 a, D3 b) {
  const D3 ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  return a + scaled(ab, t);
}

// The nearest point of a triangle: the projection onto its plane if it lies
// inside, else the nearest of the three edges' nearest points.
double distance_to_triangle(D3 p, D3 a, D3 b, D3 c) {
  const D3 n = cross(b - a, c - a);
  const D3 q = p - scaled(n, dot(p - a, n) / dot(n, n));
  const bool inside = dot(cross(b - a, q - a), n) >= 0 && dot(cross(c - b, q - b), n) >= 0 &&
                      dot(cross(a - c, q - c), n) >= 0;
  if (inside) return std::sqrt(dot(p - q, p - q));
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [s, e] : {std::pair{a, b}, {b, c}, {c, a}}) {
    const D3 on = closest_on_segment(p, s, e);
    best = std::min(best, std::sqrt(dot(p - on, p - on)));
  }
  return best;
}

double brute_force_distance(const TriangleMesh& mesh, Vec3f point) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    if (mesh.classify(i) != TriangleFlag::valid) continue;
    const TriangleVertices tri = mesh.vertices(i);
    best = std::min(best, distance_to_triangle(d3(point), d3(tri.v0), d3(tri.v1), d3(tri.v2)));
  }
  return best;
}

std::vector<Vec3f> query_points(const Aabb& box, std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  const Vec3f extent = box.extent();
  std::uniform_real_distribution<float> unit(-0.5f, 1.5f);  // inside the box and around it
  std::vector<Vec3f> points(count);
  for (Vec3f& p : points) p = box.min + Vec3f{unit(rng) * extent.x, unit(rng) * extent.y, unit(rng) * extent.z};
  points.push_back(box.min + extent * 1000.0f);  // far away
  return points;
}

TEST(ClosestPoint, DistancesMatchABruteForce) {
  for (const TriangleMesh& mesh : {gen::displaced_sphere(10), gen::uniform_triangles(800, 3),
                                   gen::clustered_triangles(800, 5), test::make_cube(0, 1)}) {
    const ClosestPointQuery query(mesh, 2);
    const std::vector<Vec3f> points = query_points(mesh.bounds(), 400, 7);
    std::vector<ClosestPoint> found(points.size());
    query.closest(points, found);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double want = brute_force_distance(mesh, points[i]);
      ASSERT_NE(found[i].prim, kInvalidPrim);
      EXPECT_NEAR(found[i].distance, want, 1e-5 * std::max(1.0, want)) << "point " << i;
      // The reported point lies on the reported triangle, at that distance.
      const TriangleVertices tri = mesh.vertices(found[i].prim);
      const Vec3f from_weights = tri.v0 * (1 - found[i].u - found[i].v) + tri.v1 * found[i].u + tri.v2 * found[i].v;
      EXPECT_NEAR(length(from_weights - found[i].point), 0.0, 1e-5 * std::max(1.0, want));
      EXPECT_NEAR(length(found[i].point - points[i]), found[i].distance, 1e-5 * std::max(1.0, want));
      EXPECT_GE(found[i].u, 0.0f);
      EXPECT_GE(found[i].v, 0.0f);
      EXPECT_LE(found[i].u + found[i].v, 1.0f + 1e-6f);
    }
  }
}

TEST(ClosestPoint, PointsOnTheSurfaceAreAtDistanceZero) {
  const TriangleMesh mesh = test::make_cube(0, 1);
  const ClosestPointQuery query(mesh, 1);
  for (const Vec3f p : {Vec3f{0.5f, 0.5f, 0.0f}, Vec3f{1, 1, 1}, Vec3f{0, 0.25f, 0.75f}}) {
    const ClosestPoint found = query.closest(p);
    EXPECT_EQ(found.distance, 0.0f);
    EXPECT_EQ(found.point.x, p.x);
  }
  // Inside: the nearest face.
  const ClosestPoint inside = query.closest({0.5f, 0.5f, 0.1f});
  EXPECT_NEAR(inside.distance, 0.1f, 1e-6f);
  EXPECT_NEAR(inside.point.z, 0.0f, 1e-6f);
}

TEST(ClosestPoint, TiesGoToTheLowestTriangleAndThreadsDoNotMatter) {
  // Two copies of every triangle: each point is equally near both.
  TriangleMesh mesh = gen::displaced_sphere(6);
  const std::size_t count = mesh.indices.size();
  for (std::size_t i = 0; i < count; ++i) mesh.indices.push_back(mesh.indices[i]);
  const std::vector<Vec3f> points = query_points(mesh.bounds(), 300, 3);
  std::vector<ClosestPoint> one(points.size()), two(points.size());
  ClosestPointQuery(mesh, 1).closest(points, one);
  ClosestPointQuery(mesh, 2).closest(points, two);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_LT(one[i].prim, count) << "point " << i;
    EXPECT_EQ(one[i].prim, two[i].prim);
    EXPECT_EQ(one[i].distance, two[i].distance);
  }
}

TEST(ClosestPoint, LargeBatchesAnswerAsOnePointAtATime) {
  // Past the batch size that is taken in Morton order; NaN and far points among them.
  const TriangleMesh mesh = gen::displaced_sphere(12);
  std::vector<Vec3f> points = query_points(mesh.bounds(), 9000, 21);
  points[17] = {std::numeric_limits<float>::quiet_NaN(), 0, 0};
  points[18] = {1e30f, -1e30f, 0};
  const ClosestPointQuery query(mesh, 2);
  std::vector<ClosestPoint> batch(points.size());
  query.closest(points, batch);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ClosestPoint one = query.closest(points[i]);
    ASSERT_EQ(batch[i].prim, one.prim) << "point " << i;
    ASSERT_EQ(batch[i].distance, one.distance) << "point " << i;
    ASSERT_EQ(batch[i].u, one.u) << "point " << i;
  }
  EXPECT_EQ(batch[17].prim, kInvalidPrim);
  EXPECT_NE(batch[18].prim, kInvalidPrim);
}

TEST(ClosestPoint, NonFiniteQueriesInvalidTrianglesAndEmptyMeshes) {
  TriangleMesh mesh = test::make_cube(0, 1);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  // A NaN corner, an index out of range and a degenerate triangle: never the answer.
  mesh.positions.push_back({nan, 0, 0});
  const auto extra = static_cast<std::uint32_t>(mesh.positions.size() - 1);
  mesh.indices.push_back({extra, 0, 1});
  mesh.indices.push_back({0, 1, extra + 5});
  mesh.indices.push_back({0, 0, 1});
  const ClosestPointQuery query(mesh, 1);
  EXPECT_EQ(query.triangle_count(), 12u);
  for (const Vec3f p : {Vec3f{nan, 0, 0}, Vec3f{inf, 0, 0}}) {
    const ClosestPoint found = query.closest(p);
    EXPECT_EQ(found.prim, kInvalidPrim);
    EXPECT_TRUE(std::isinf(found.distance));
  }
  EXPECT_LT(query.closest({5, 5, 5}).prim, 12u);
  const ClosestPointQuery empty(TriangleMesh{}, 1);
  EXPECT_EQ(empty.closest({0, 0, 0}).prim, kInvalidPrim);
  std::vector<ClosestPoint> out(2);
  const std::vector<Vec3f> three(3);
  EXPECT_THROW(query.closest(three, out), std::invalid_argument);
}

TEST(ClosestPoint, FarCoordinatesWhereFloatBoxDistancesOverflow) {
  // Box distances are squared in float, which overflows past 1.8e19; such
  // boxes must still be walked (their true distance may beat the best).
  TriangleMesh mesh = gen::clustered_triangles(300, 9);
  for (Vec3f& p : mesh.positions) p = p * 1e20f;
  const ClosestPointQuery query(mesh, 1);
  const std::vector<Vec3f> points = query_points(mesh.bounds(), 200, 4);
  for (const Vec3f& point : points) {
    const ClosestPoint found = query.closest(point);
    const double want = brute_force_distance(mesh, point);
    ASSERT_NE(found.prim, kInvalidPrim);
    EXPECT_NEAR(found.distance, want, 1e-5 * want);
  }
}

TEST(ClosestPoint, TheAvx2WalkAnswersAsThePortableOneToTheBit) {
  if (!closest_point::avx2::compiled() || !bvh::cpu_has_avx2()) GTEST_SKIP() << "no AVX2 here";
  for (const TriangleMesh& mesh : {gen::displaced_sphere(12), gen::clustered_triangles(3000, 2)}) {
    BuildOptions options;
    options.threads = 1;
    const auto tree = bvh::collapse_to_wide<closest_point::kWidth>(
        bvh::BinnedSahBuilder(options, bvh::kPackWidth).build(mesh));
    const std::vector<Vec3f> points = query_points(mesh.bounds(), 3000, 11);
    std::vector<std::uint64_t> order(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) order[i] = i;  // any order: each seeded by the one before
    std::vector<ClosestPoint> portable(points.size()), avx2(points.size());
    closest_point::portable::answer_in_order(tree, points, order, 0, points.size(), portable);
    closest_point::avx2::answer_in_order(tree, points, order, 0, points.size(), avx2);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const ClosestPoint one = closest_point::portable::answer_one(tree, points[i]);
      ASSERT_EQ(portable[i].prim, avx2[i].prim) << "point " << i;
      ASSERT_EQ(portable[i].prim, one.prim) << "point " << i;
      ASSERT_EQ(portable[i].distance, avx2[i].distance) << "point " << i;
      ASSERT_EQ(portable[i].u, avx2[i].u) << "point " << i;
      ASSERT_EQ(portable[i].v, avx2[i].v) << "point " << i;
      ASSERT_EQ(portable[i].point.x, avx2[i].point.x) << "point " << i;
    }
  }
}

}  // namespace
}  // namespace rtaccel
