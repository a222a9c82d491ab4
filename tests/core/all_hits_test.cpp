// The all-hits query: every crossing once. Checked against closed-form
// answers (a ray through a closed mesh crosses it an even number of times
// from outside and an odd number from inside; rays through the shared
// edges and corners of a cube), against a brute force in double precision
// on rays that pass near no edge, and against the closest-hit query.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/all_hits.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

Vec3f random_direction(std::mt19937& rng) {
  std::normal_distribution<float> normal;
  for (;;) {
    const Vec3f d{normal(rng), normal(rng), normal(rng)};
    if (length(d) > 1e-3f) return d;
  }
}

TEST(AllHits, ClosedMeshesAreCrossedAnEvenNumberOfTimesFromOutsideAndOddFromInside) {
  for (const TriangleMesh& mesh : {gen::displaced_sphere(12), test::make_cube(0, 1)}) {
    const AllHitsQuery query(mesh, 2);
    const Aabb box = mesh.bounds();
    const Vec3f centre = box.center();
    std::mt19937 rng(5);
    std::vector<Ray> outside, inside;
    for (int i = 0; i < 2000; ++i) {
      const Vec3f d = random_direction(rng);
      outside.push_back(test::make_ray(centre - d * 10.0f, d));
      inside.push_back(test::make_ray(centre, d));
    }
    std::vector<std::uint32_t> out_counts(outside.size()), in_counts(inside.size());
    query.count(outside, out_counts);
    query.count(inside, in_counts);
    std::size_t crossing = 0;
    for (std::size_t i = 0; i < outside.size(); ++i) {
      EXPECT_EQ(out_counts[i] % 2, 0u) << "outside ray " << i;
      EXPECT_EQ(in_counts[i] % 2, 1u) << "inside ray " << i;
      crossing += out_counts[i] != 0;
    }
    EXPECT_GT(crossing, outside.size() / 2);
  }
}

TEST(AllHits, SharedEdgesAndCornersOfACubeCountOnce) {
  const TriangleMesh cube = test::make_cube(0, 1);
  const AllHitsQuery query(cube, 1);
  const auto count = [&](Vec3f org, Vec3f dir) { return query.count(test::make_ray(org, dir)); };
  // Through face centres, through the faces' diagonals (the edge their two
  // triangles share, whichever diagonal the cube was cut along), through
  // the middle of the cube's own edges, and through two opposite corners.
  EXPECT_EQ(count({0.5f, 0.5f, -1}, {0, 0, 1}), 2u);
  for (const float p : {0.25f, 0.75f}) {
    EXPECT_EQ(count({p, p, -1}, {0, 0, 1}), 2u) << p;
    EXPECT_EQ(count({p, 1 - p, -1}, {0, 0, 1}), 2u) << p;
    EXPECT_EQ(count({-1, p, p}, {1, 0, 0}), 2u) << p;
    EXPECT_EQ(count({p, -1, 1 - p}, {0, 1, 0}), 2u) << p;
  }
  EXPECT_EQ(count({0.5f, -1, -1}, {0, 1, 1}), 2u);  // in through the edge y = z = 0, out through y = z = 1
  EXPECT_EQ(count({-1, -1, -1}, {1, 1, 1}), 2u);    // in through corner (0, 0, 0), out through (1, 1, 1)
  EXPECT_EQ(count({-1, 2, -1}, {1, -1, 1}), 2u);    // corners (0, 1, 0) and (1, 0, 1)
  // The hits come sorted by t, on the right faces.
  std::vector<SurfaceHit> hits;
  query.hits(test::make_ray({0.25f, 0.25f, -1}, {0, 0, 1}), hits);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].t, 1.0f);
  EXPECT_EQ(hits[1].t, 2.0f);
  // tmin and tmax bound them.
  Ray shorter = test::make_ray({0.25f, 0.25f, -1}, {0, 0, 1}, 0.0f, 1.5f);
  EXPECT_EQ(query.count(shorter), 1u);
}

// Moller-Trumbore in double, strictly inside: the crossings of a ray that
// passes near no edge.
int brute_force_count(const TriangleMesh& mesh, const Ray& ray, bool& near_an_edge) {
  int crossings = 0;
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    if (mesh.classify(i) != TriangleFlag::valid) continue;
    const TriangleVertices tri = mesh.vertices(i);
    const double o[3] = {ray.org.x, ray.org.y, ray.org.z}, d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
    double e1[3], e2[3], s[3];
    for (int k = 0; k < 3; ++k) {
      e1[k] = double(tri.v1[k]) - tri.v0[k];
      e2[k] = double(tri.v2[k]) - tri.v0[k];
      s[k] = o[k] - tri.v0[k];
    }
    const double p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
    const double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (std::fabs(det) < 1e-12) continue;
    const double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
    const double q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
    const double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    const double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    const double margin = 1e-4;
    const bool inside = u > 0 && v > 0 && u + v < 1;
    if (std::fabs(u) < margin || std::fabs(v) < margin || std::fabs(1 - u - v) < margin) {
      if (u > -margin && v > -margin && u + v < 1 + margin) near_an_edge = true;
    }
    if (inside && t >= ray.tmin && t <= ray.tmax) ++crossings;
  }
  return crossings;
}

TEST(AllHits, CountsMatchABruteForceAndTheFirstHitIsTheClosest) {
  for (const TriangleMesh& mesh : {gen::uniform_triangles(3000, 4), gen::clustered_triangles(3000, 2)}) {
    const AllHitsQuery query(mesh, 2);
    const auto closest = test::build(mesh, "bvh8");
    std::mt19937 rng(11);
    const Aabb box = mesh.bounds();
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::size_t checked = 0, several = 0;
    for (int i = 0; i < 400; ++i) {
      const Vec3f target = box.min + box.extent() * Vec3f{unit(rng), unit(rng), unit(rng)};
      const Vec3f d = random_direction(rng);
      const Ray ray = test::make_ray(target - d * 3.0f, d);
      bool near_an_edge = false;
      const int want = brute_force_count(mesh, ray, near_an_edge);
      if (near_an_edge) continue;
      ++checked;
      std::vector<SurfaceHit> hits;
      query.hits(ray, hits);
      EXPECT_EQ(int(hits.size()), want) << "ray " << i;
      EXPECT_EQ(query.count(ray), std::uint32_t(want));
      several += want > 1;
      const Hit first = test::trace_closest(*closest, {ray})[0];
      if (!hits.empty()) {
        EXPECT_EQ(hits[0].t, first.t) << "ray " << i;
        EXPECT_EQ(hits[0].prim, first.prim) << "ray " << i;
      }
      for (std::size_t k = 1; k < hits.size(); ++k) EXPECT_LE(hits[k - 1].t, hits[k].t);
    }
    EXPECT_GT(checked, 300u);
    EXPECT_GT(several, 10u);
  }
}

TEST(AllHits, BatchesDegenerateRaysAndEmptyMeshes) {
  const TriangleMesh sphere = gen::displaced_sphere(8);
  const AllHitsQuery query(sphere, 2);
  std::vector<Ray> rays;
  std::mt19937 rng(3);
  for (int i = 0; i < 700; ++i) {
    const Vec3f d = random_direction(rng);
    rays.push_back(test::make_ray(d * -5.0f, d));
  }
  rays.push_back(test::make_ray({0, 0, -5}, {0, 0, 0}));                              // no direction
  rays.push_back(test::make_ray({std::nanf(""), 0, -5}, {0, 0, 1}));                   // NaN origin
  std::vector<std::size_t> first;
  std::vector<SurfaceHit> hits;
  query.hits(rays, first, hits);
  ASSERT_EQ(first.size(), rays.size() + 1);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    std::vector<SurfaceHit> one;
    query.hits(rays[i], one);
    ASSERT_EQ(first[i + 1] - first[i], one.size()) << "ray " << i;
    for (std::size_t k = 0; k < one.size(); ++k) EXPECT_EQ(hits[first[i] + k].prim, one[k].prim);
  }
  EXPECT_EQ(first[rays.size()] - first[rays.size() - 2], 0u);
  const AllHitsQuery empty(TriangleMesh{}, 1);
  EXPECT_EQ(empty.count(rays[0]), 0u);
  std::vector<std::uint32_t> counts(3);
  EXPECT_THROW(query.count(rays, counts), std::invalid_argument);
}

}  // namespace
}  // namespace rtaccel
