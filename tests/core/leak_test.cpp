// The leak test: on closed meshes, every ray that starts inside must hit, and
// so must every ray from outside aimed at a point of the surface. Targets are
// the hardest places for a ray-triangle test: exactly at shared vertices,
// on shared edges, and random points on the triangles.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

// The surface of the box [lo, hi]^3 cut into n x n squares per face, two
// triangles each, with every lattice vertex shared by index between faces.
TriangleMesh make_subdivided_cube(int n, float lo, float hi) {
  TriangleMesh mesh;
  const int side = n + 1;
  std::vector<std::uint32_t> vertex_index(std::size_t(side) * side * side, kInvalidPrim);
  auto vertex = [&](int i, int j, int k) {
    std::uint32_t& index = vertex_index[(std::size_t(k) * side + j) * side + i];
    if (index == kInvalidPrim) {
      index = static_cast<std::uint32_t>(mesh.positions.size());
      auto coordinate = [&](int c) { return lo + (hi - lo) * float(c) / float(n); };
      mesh.positions.push_back({coordinate(i), coordinate(j), coordinate(k)});
    }
    return index;
  };
  // Each face: a fixed axis at 0 or n, two running axes.
  for (int axis = 0; axis < 3; ++axis) {
    for (int fixed : {0, n}) {
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          int corner[4][3];
          const int offsets[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
          for (int c = 0; c < 4; ++c) {
            corner[c][axis] = fixed;
            corner[c][(axis + 1) % 3] = a + offsets[c][0];
            corner[c][(axis + 2) % 3] = b + offsets[c][1];
          }
          std::uint32_t q[4];
          for (int c = 0; c < 4; ++c) q[c] = vertex(corner[c][0], corner[c][1], corner[c][2]);
          // Alternate the diagonal so both diagonal directions are exercised.
          if ((a + b) % 2 == 0) {
            mesh.indices.push_back({q[0], q[1], q[2]});
            mesh.indices.push_back({q[0], q[2], q[3]});
          } else {
            mesh.indices.push_back({q[0], q[1], q[3]});
            mesh.indices.push_back({q[1], q[2], q[3]});
          }
        }
      }
    }
  }
  return mesh;
}

// Points on the surface: every vertex, the midpoint of every triangle edge,
// and random points inside triangles, repeated to `count` targets.
std::vector<Vec3f> surface_targets(const TriangleMesh& mesh, std::size_t count, std::mt19937& rng) {
  std::vector<Vec3f> targets;
  targets.reserve(count);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::uniform_int_distribution<std::size_t> pick_triangle(0, mesh.triangle_count() - 1);
  std::size_t vertex = 0, triangle = 0;
  while (targets.size() < count) {
    switch (targets.size() % 3) {
      case 0:
        targets.push_back(mesh.positions[vertex++ % mesh.positions.size()]);
        break;
      case 1: {
        const TriangleVertices t = mesh.vertices(triangle % mesh.triangle_count());
        const Vec3f corners[3] = {t.v0, t.v1, t.v2};
        const int edge = int(triangle / mesh.triangle_count()) % 3;
        targets.push_back((corners[edge] + corners[(edge + 1) % 3]) * 0.5f);
        ++triangle;
        break;
      }
      default: {
        const TriangleVertices t = mesh.vertices(pick_triangle(rng));
        float u = unit(rng), v = unit(rng);
        if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
        targets.push_back(t.v0 + (t.v1 - t.v0) * u + (t.v2 - t.v0) * v);
      }
    }
  }
  return targets;
}

struct LeakCase {
  std::string name;
  TriangleMesh mesh;
  Vec3f centre;
  float inner_radius;  // origins inside: within this distance of centre
  float outer_radius;  // origins outside: at this distance from centre
};

// Rays from an interior point toward each target, or the same line walked
// the other way: from outside the mesh's bounds, through the target, toward
// the interior point. Either way the ray must cross the closed surface (a ray
// that merely grazes a silhouette from outside would prove nothing).
std::vector<Ray> leak_rays(const LeakCase& scene, const std::vector<Vec3f>& targets, std::mt19937& rng, bool inside) {
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<Ray> rays;
  rays.reserve(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    Vec3f offset{gauss(rng), gauss(rng), gauss(rng)};
    offset = normalize(offset);
    // A fifth of them from the exact centre, the rest from random interior points.
    const Vec3f interior = i % 5 == 0 ? scene.centre : scene.centre + offset * (scene.inner_radius * unit(rng));
    Ray ray;
    if (inside) {
      ray.org = interior;
      ray.dir = targets[i] - interior;
    } else {
      ray.org = targets[i] + normalize(targets[i] - interior) * scene.outer_radius;
      ray.dir = interior - ray.org;
    }
    rays.push_back(ray);
  }
  return rays;
}

std::size_t count_misses(const Accelerator& accel, const std::vector<Ray>& rays) {
  const auto hits = test::trace_closest(accel, rays);
  std::size_t misses = 0;
  for (const Hit& hit : hits) misses += !hit.is_hit();
  const auto occluded = test::trace_any(accel, rays);
  for (auto o : occluded) misses += !o;
  return misses;
}

class LeakTest : public ::testing::TestWithParam<std::string> {};

TEST_P(LeakTest, ClosedMeshesNeverLeak) {
  std::vector<LeakCase> scenes;
  scenes.push_back({"sphere:40", gen::displaced_sphere(40), {0, 0, 0}, 0.6f, 3.0f});
  // Odd bounds, so that lattice coordinates are not exact binary fractions.
  scenes.push_back({"cube 48x48 per face", make_subdivided_cube(48, -0.7310013f, 1.1370029f),
                    {0.2030008f, 0.2030008f, 0.2030008f}, 0.85f, 4.0f});
  const bool naive = GetParam() == "naive";
  // naive tests every triangle per ray: a sample is enough to show it agrees.
  const std::size_t rays_per_set = naive ? 3000 : 250000;
  std::mt19937 rng(2024);
  std::size_t total_rays = 0;
  for (const LeakCase& scene : scenes) {
    ASSERT_EQ(scene.mesh.validate().valid, scene.mesh.triangle_count());
    auto accel = test::build(scene.mesh, GetParam(), 0);
    const std::vector<Vec3f> targets = surface_targets(scene.mesh, rays_per_set, rng);
    for (bool inside : {true, false}) {
      const std::vector<Ray> rays = leak_rays(scene, targets, rng, inside);
      total_rays += rays.size();
      EXPECT_EQ(count_misses(*accel, rays), 0u)
          << GetParam() << " on " << scene.name << ", rays from " << (inside ? "inside" : "outside");
    }
  }
  if (!naive) {
    EXPECT_GE(total_rays, 1000000u);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryAccelerator, LeakTest, ::testing::ValuesIn(accelerator_names()),
                         test::accel_param_name);

}  // namespace
}  // namespace rtaccel
