#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

TEST(Triangle, BarycentricsAndDistanceMatchClosedForm) {
  const auto tri = PrecomputedTriangle::from_vertices({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  TriangleHit hit{};
  ASSERT_TRUE(intersect_triangle(tri, {0.25f, 0.5f, 2}, {0, 0, -1}, 0, kInf, hit));
  EXPECT_FLOAT_EQ(hit.t, 2.0f);
  EXPECT_FLOAT_EQ(hit.u, 0.25f);  // weight of the second vertex (1,0,0)
  EXPECT_FLOAT_EQ(hit.v, 0.5f);   // weight of the third vertex (0,1,0)
}

TEST(Triangle, UnnormalizedDirectionGivesTInUnitsOfDir) {
  const auto tri = PrecomputedTriangle::from_vertices({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  TriangleHit hit{};
  ASSERT_TRUE(intersect_triangle(tri, {0.2f, 0.2f, 4}, {0, 0, -4}, 0, kInf, hit));
  EXPECT_FLOAT_EQ(hit.t, 1.0f);
}

TEST(Triangle, ParallelOutsideAndOutOfIntervalMiss) {
  const auto tri = PrecomputedTriangle::from_vertices({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  TriangleHit hit{};
  EXPECT_FALSE(intersect_triangle(tri, {-1, 0.2f, 0}, {1, 0, 0}, 0, kInf, hit));  // in the plane
  EXPECT_FALSE(intersect_triangle(tri, {0.8f, 0.8f, 1}, {0, 0, -1}, 0, kInf, hit));  // beyond the hypotenuse
  EXPECT_FALSE(intersect_triangle(tri, {0.2f, 0.2f, 1}, {0, 0, -1}, 0, 0.5f, hit));
  EXPECT_FALSE(intersect_triangle(tri, {0.2f, 0.2f, 1}, {0, 0, 1}, 0, kInf, hit));  // behind the origin
}

TEST(Triangle, NaNRayNeverHits) {
  const auto tri = PrecomputedTriangle::from_vertices({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  TriangleHit hit{};
  EXPECT_FALSE(intersect_triangle(tri, {kNaN, 0.2f, 1}, {0, 0, -1}, 0, kInf, hit));
  EXPECT_FALSE(intersect_triangle(tri, {0.2f, 0.2f, 1}, {0, kNaN, -1}, 0, kInf, hit));
}

TEST(Triangle, TinyDeterminantDoesNotLetNaNThrough) {
  // A triangle of denormal size: det underflows toward zero and 1/det may be
  // infinite; the test must reject rather than report NaN barycentrics.
  const float tiny = 1e-30f;
  const auto tri = PrecomputedTriangle::from_vertices({0, 0, 0}, {tiny, 0, 0}, {0, tiny, 0});
  TriangleHit hit{};
  if (intersect_triangle(tri, {0.5f, 0.5f, 1}, {0, 0, -1}, 0, kInf, hit)) {
    EXPECT_FALSE(std::isnan(hit.t) || std::isnan(hit.u) || std::isnan(hit.v));
  }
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
