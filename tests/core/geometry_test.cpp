#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "rtaccel/geometry.hpp"
#include "rtaccel/ray_box.hpp"
#include "rtaccel/triangle.hpp"

namespace rtaccel {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool box_hit(Vec3f org, Vec3f dir, float& entry, float tmin = 0.0f, float tmax = kInf) {
  Ray ray;
  ray.org = org;
  ray.dir = dir;
  return intersect_box({0, 0, 0}, {1, 1, 1}, BoxTestRay(ray), tmin, tmax, entry);
}

TEST(RayBox, HitsFromOutsideAlongEachAxis) {
  float entry = 0;
  EXPECT_TRUE(box_hit({-1, 0.5f, 0.5f}, {1, 0, 0}, entry));
  EXPECT_FLOAT_EQ(entry, 1.0f);
  EXPECT_TRUE(box_hit({0.5f, 3, 0.5f}, {0, -2, 0}, entry));
  EXPECT_FLOAT_EQ(entry, 1.0f);
  EXPECT_TRUE(box_hit({0.5f, 0.5f, -4}, {0, 0, 1}, entry));
  EXPECT_FLOAT_EQ(entry, 4.0f);
}

TEST(RayBox, ZeroDirectionComponentOutsideSlabMisses) {
  float entry = 0;
  EXPECT_FALSE(box_hit({-1, 2, 0.5f}, {1, 0, 0}, entry));      // y outside, dir.y == +0
  EXPECT_FALSE(box_hit({-1, 2, 0.5f}, {1, -0.0f, 0}, entry));  // dir.y == -0
  EXPECT_FALSE(box_hit({-1, 0.5f, -0.5f}, {1, 0, 0}, entry));
}

TEST(RayBox, OriginOnSlabPlaneWithZeroDirectionCountsAsInside) {
  // 0 * inf would be NaN: the test must treat the ray as lying in the slab.
  float entry = 0;
  EXPECT_TRUE(box_hit({-1, 0, 0.5f}, {1, 0, 0}, entry));
  EXPECT_TRUE(box_hit({-1, 1, 0.5f}, {1, -0.0f, 0}, entry));
  EXPECT_TRUE(box_hit({-1, 1, 1}, {1, 0, 0}, entry));
  EXPECT_FALSE(std::isnan(entry));
  // The NaN can fall on any axis and on either slab plane, with +0 or -0.
  for (int axis = 0; axis < 3; ++axis) {
    for (float plane : {0.0f, 1.0f}) {
      for (float zero : {0.0f, -0.0f}) {
        const int across = (axis + 1) % 3;  // the axis the ray travels along
        Vec3f org{0.5f, 0.5f, 0.5f}, dir{zero, zero, zero};
        org[axis] = plane;
        org[across] = -1.0f;
        dir[across] = 1.0f;
        EXPECT_TRUE(box_hit(org, dir, entry)) << "axis " << axis << " plane " << plane;
        EXPECT_FLOAT_EQ(entry, 1.0f);
        org[axis] = plane == 0.0f ? -0.25f : 1.25f;  // just outside that slab
        EXPECT_FALSE(box_hit(org, dir, entry)) << "axis " << axis << " plane " << plane;
      }
    }
  }
}

TEST(RayBox, RayStartingInsideEntersAtTmin) {
  float entry = -1;
  EXPECT_TRUE(box_hit({0.5f, 0.5f, 0.5f}, {0.3f, -0.2f, 0.9f}, entry, 0.25f));
  EXPECT_FLOAT_EQ(entry, 0.25f);
}

TEST(RayBox, IntervalLimitsAreHonoured) {
  float entry = 0;
  EXPECT_FALSE(box_hit({-1, 0.5f, 0.5f}, {1, 0, 0}, entry, 0.0f, 0.5f));  // ends before the box
  EXPECT_FALSE(box_hit({-1, 0.5f, 0.5f}, {1, 0, 0}, entry, 3.0f, kInf));  // starts after it
  EXPECT_FALSE(box_hit({-1, 0.5f, 0.5f}, {-1, 0, 0}, entry));             // points away
}

TEST(RayBox, TouchingAnEdgeOrFaceIsAHit) {
  float entry = 0;
  EXPECT_TRUE(box_hit({-1, 1, 1}, {1, 0, 0}, entry));  // along an edge of the box
  EXPECT_TRUE(box_hit({-1, -1, 0.5f}, {1, 1, 0}, entry));  // through the corner edge x=0,y=0
}

// Both triangle tests must give the same closed-form answers.
template <class IntersectionTest>
class TriangleTestSuite : public ::testing::Test {
 protected:
  static bool hit_test(const TriangleVertices& tri, Vec3f org, Vec3f dir, float tmin, float tmax, TriangleHit& hit) {
    Ray ray;
    ray.org = org;
    ray.dir = dir;
    return IntersectionTest::intersect(tri, typename IntersectionTest::RayData(ray), tmin, tmax, hit);
  }
};
using TriangleTests = ::testing::Types<WatertightTest, MollerTrumboreTest>;
TYPED_TEST_SUITE(TriangleTestSuite, TriangleTests);

const TriangleVertices kUnitTriangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

TYPED_TEST(TriangleTestSuite, BarycentricsAndDistanceMatchClosedForm) {
  TriangleHit hit{};
  ASSERT_TRUE(this->hit_test(kUnitTriangle, {0.25f, 0.5f, 2}, {0, 0, -1}, 0, kInf, hit));
  EXPECT_FLOAT_EQ(hit.t, 2.0f);
  EXPECT_FLOAT_EQ(hit.u, 0.25f);  // weight of the second vertex (1,0,0)
  EXPECT_FLOAT_EQ(hit.v, 0.5f);   // weight of the third vertex (0,1,0)
  // From the other side, along a slanted direction with -z dominant and +x dominant.
  ASSERT_TRUE(this->hit_test(kUnitTriangle, {0.25f, 0.5f, -1}, {0.1f, 0.0f, 1}, 0, kInf, hit));
  EXPECT_FLOAT_EQ(hit.t, 1.0f);
  EXPECT_NEAR(hit.u, 0.35f, 1e-6f);
  const TriangleVertices upright{{0, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // in the x = 0 plane
  ASSERT_TRUE(this->hit_test(upright, {-2, 0.25f, 0.25f}, {1, 0.01f, 0}, 0, kInf, hit));
  EXPECT_FLOAT_EQ(hit.t, 2.0f);
  EXPECT_NEAR(hit.u, 0.27f, 1e-6f);
  EXPECT_NEAR(hit.v, 0.25f, 1e-6f);
}

TYPED_TEST(TriangleTestSuite, UnnormalizedDirectionGivesTInUnitsOfDir) {
  TriangleHit hit{};
  ASSERT_TRUE(this->hit_test(kUnitTriangle, {0.2f, 0.2f, 4}, {0, 0, -4}, 0, kInf, hit));
  EXPECT_FLOAT_EQ(hit.t, 1.0f);
}

TYPED_TEST(TriangleTestSuite, ParallelOutsideAndOutOfIntervalMiss) {
  TriangleHit hit{};
  EXPECT_FALSE(this->hit_test(kUnitTriangle, {-1, 0.2f, 0}, {1, 0, 0}, 0, kInf, hit));      // in the plane
  EXPECT_FALSE(this->hit_test(kUnitTriangle, {0.8f, 0.8f, 1}, {0, 0, -1}, 0, kInf, hit));   // beyond the hypotenuse
  EXPECT_FALSE(this->hit_test(kUnitTriangle, {0.2f, 0.2f, 1}, {0, 0, -1}, 0, 0.5f, hit));   // ends before it
  EXPECT_FALSE(this->hit_test(kUnitTriangle, {0.2f, 0.2f, 1}, {0, 0, 1}, 0, kInf, hit));    // behind the origin
  EXPECT_FALSE(this->hit_test(kUnitTriangle, {0.2f, 0.2f, 1}, {0, 0, 0}, 0, kInf, hit));    // zero direction
}

TYPED_TEST(TriangleTestSuite, NaNRayNeverHits) {
  TriangleHit hit{};
  EXPECT_FALSE(this->hit_test(kUnitTriangle, {kNaN, 0.2f, 1}, {0, 0, -1}, 0, kInf, hit));
  EXPECT_FALSE(this->hit_test(kUnitTriangle, {0.2f, 0.2f, 1}, {0, kNaN, -1}, 0, kInf, hit));
}

TYPED_TEST(TriangleTestSuite, TinyTriangleDoesNotLetNaNThrough) {
  // Denormal-sized: the determinant underflows and 1/det may be infinite;
  // the test must reject rather than report NaN barycentrics.
  const float tiny = 1e-30f;
  const TriangleVertices tri{{0, 0, 0}, {tiny, 0, 0}, {0, tiny, 0}};
  TriangleHit hit{};
  if (this->hit_test(tri, {tiny / 4, tiny / 4, 1}, {0, 0, -1}, 0, kInf, hit)) {
    EXPECT_FALSE(std::isnan(hit.t) || std::isnan(hit.u) || std::isnan(hit.v));
  }
}

TEST(WatertightTest, RaysThroughSharedEdgesAndVerticesNeverLeak) {
  // A fan of triangles around an off-grid centre, with coordinates that are
  // not exactly representable sums: rays aimed exactly at the shared edges'
  // points and at the shared vertices must hit at least one triangle.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  const Vec3f centre{0.1234567f, -0.7654321f, 0.3141593f};
  constexpr int kSpokes = 16;
  std::vector<Vec3f> rim;
  for (int k = 0; k < kSpokes; ++k) {
    const float angle = 6.2831853f * float(k) / kSpokes;
    // Small jitter keeps the rim in angular order, so no two triangles fold
    // over each other as seen from above.
    rim.push_back(centre + Vec3f{std::cos(angle) + 0.1f * jitter(rng), std::sin(angle) + 0.1f * jitter(rng), jitter(rng)});
  }
  std::vector<TriangleVertices> fan;
  for (int k = 0; k < kSpokes; ++k) fan.push_back({centre, rim[k], rim[(k + 1) % kSpokes]});
  int misses = 0, rays = 0;
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3f org{jitter(rng) * 3, jitter(rng) * 3, 5.0f + jitter(rng)};
    const int k = trial % kSpokes;
    // A point on the spoke centre -> rim[k], shared by triangles k-1 and k.
    const float s = unit(rng);
    const Vec3f target = trial % 5 == 0 ? centre : centre + (rim[k] - centre) * s;
    Ray ray;
    ray.org = org;
    ray.dir = target - org;
    const WatertightTest::RayData data(ray);
    bool any = false;
    TriangleHit hit{};
    for (const TriangleVertices& tri : fan) any |= WatertightTest::intersect(tri, data, 0, kInf, hit);
    misses += !any;
    ++rays;
  }
  EXPECT_EQ(rays, 2000);
  EXPECT_EQ(misses, 0);
}

TEST(Ray, DegenerateRays) {
  Ray ray;
  ray.dir = {0, 0, 1};
  EXPECT_FALSE(is_degenerate_ray(ray));
  ray.tmin = 2;
  ray.tmax = 1;
  EXPECT_TRUE(is_degenerate_ray(ray));
  ray.tmin = 0;
  ray.tmax = kNaN;
  EXPECT_TRUE(is_degenerate_ray(ray));
  ray.tmax = kInf;
  ray.org.y = kNaN;
  EXPECT_TRUE(is_degenerate_ray(ray));
}

TEST(Aabb, EmptyAbsorbsAndHalfArea) {
  Aabb box;
  EXPECT_TRUE(box.is_empty());
  EXPECT_EQ(box.half_area(), 0.0f);
  box.extend(Vec3f{1, 2, 3});
  box.extend(Vec3f{2, 4, 6});
  EXPECT_FALSE(box.is_empty());
  EXPECT_FLOAT_EQ(box.half_area(), 1 * 2 + 2 * 3 + 3 * 1);
  EXPECT_EQ(box.largest_axis(), 2);
}

}  // namespace
}  // namespace rtaccel
