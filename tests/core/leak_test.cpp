// The leak test: on closed meshes, every ray that starts inside must hit, and
// so must every ray from outside aimed at a point of the surface. Targets are
// the hardest places for a ray-triangle test: exactly at shared vertices,
// on shared edges, and random points on the triangles. The same holds for a
// closed mesh instanced through a Scene under an affine transform.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/io/mesh_import.hpp"
#include "rtaccel/scene.hpp"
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
  // Where no ball around a centre is known to be inside (a real, non-convex
  // mesh): interior points checked by winding number, used instead.
  std::vector<Vec3f> interior_points = {};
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
    const Vec3f interior = !scene.interior_points.empty() ? scene.interior_points[i % scene.interior_points.size()]
                           : i % 5 == 0 ? scene.centre
                                        : scene.centre + offset * (scene.inner_radius * unit(rng));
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

// The same property through a scene: the sphere instanced twice, under a
// rotation with an anisotropic scale and under a small scale far from the
// origin, the rays made in world space at the transformed vertices, edge
// midpoints and interior points. The scene carries each ray into the
// instance's object space in float; a ray from inside must still leave the
// closed surface there, and one from outside through an interior point must
// still cross it. Each ray must hit the instance it was aimed at (the two lie
// far apart, so no ray reaches the other first).
Vec3f to_world(const Transform3x4& t, Vec3f p) {
  Vec3f out;
  for (int row = 0; row < 3; ++row)
    out[row] = static_cast<float>(double(t.m[row * 4]) * p.x + double(t.m[row * 4 + 1]) * p.y +
                                  double(t.m[row * 4 + 2]) * p.z + double(t.m[row * 4 + 3]));
  return out;
}

// Rotation by `angle` about the unit axis, times diag(scale), then the offset.
Transform3x4 rotate_scale_translate(Vec3f axis, double angle, Vec3f scale, Vec3f offset) {
  const double c = std::cos(angle), s = std::sin(angle), k = 1.0 - c;
  const double x = axis.x, y = axis.y, z = axis.z;
  const double r[3][3] = {{c + x * x * k, x * y * k - z * s, x * z * k + y * s},
                          {y * x * k + z * s, c + y * y * k, y * z * k - x * s},
                          {z * x * k - y * s, z * y * k + x * s, c + z * z * k}};
  Transform3x4 t;
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) t.m[row * 4 + column] = static_cast<float>(r[row][column] * scale[column]);
    t.m[row * 4 + 3] = offset[row];
  }
  return t;
}

class SceneLeakTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SceneLeakTest, InstancedTransformedSphereNeverLeaks) {
  const TriangleMesh sphere = gen::displaced_sphere(40);  // radius 0.8 to 1.2
  ASSERT_EQ(sphere.validate().valid, sphere.triangle_count());
  SceneOptions options;
  options.build.accel = GetParam();
  auto object = std::make_shared<Scene>(options);
  object->add_mesh(sphere);
  object->commit();
  struct Placement {
    const char* name;
    Transform3x4 transform;
    float largest_scale;
  };
  const Placement placements[] = {
      {"rotated, scaled (2.5, 0.7, 1.3), translated",
       rotate_scale_translate({0.36f, 0.48f, 0.8f}, 0.9, {2.5f, 0.7f, 1.3f}, {5.1f, -3.3f, 12.7f}), 2.5f},
      {"rotated, scaled 1/1000, 1000 from the origin",
       rotate_scale_translate({0.6f, 0.0f, 0.8f}, 2.3, {1e-3f, 1e-3f, 1e-3f}, {1000.3f, -700.1f, 250.7f}), 1e-3f},
  };
  Scene world(options);
  for (std::uint32_t i = 0; i < 2; ++i) world.add_instance(object, placements[i].transform, 0xFFFFFFFFu, 70 + i);
  world.commit();

  const bool naive = GetParam() == "naive";
  const std::size_t rays_per_set = naive ? 600 : 100000;
  std::mt19937 rng(2025);
  std::size_t total_rays = 0;
  for (std::uint32_t i = 0; i < 2; ++i) {
    const Placement& placement = placements[i];
    std::vector<Vec3f> targets = surface_targets(sphere, rays_per_set, rng);
    for (Vec3f& target : targets) target = to_world(placement.transform, target);
    // Interior points: the centre, then random points within 0.6 of it
    // (inside the sphere's smallest radius), carried into world space.
    LeakCase scene{placement.name, {}, {}, 0.0f, 3.0f * placement.largest_scale};
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    scene.interior_points.push_back(to_world(placement.transform, {0, 0, 0}));
    while (scene.interior_points.size() < 4096) {
      const Vec3f offset = normalize(Vec3f{gauss(rng), gauss(rng), gauss(rng)}) * (0.6f * unit(rng));
      scene.interior_points.push_back(to_world(placement.transform, offset));
    }
    for (bool inside : {true, false}) {
      const std::vector<Ray> rays = leak_rays(scene, targets, rng, inside);
      total_rays += rays.size();
      std::vector<Hit> hits(rays.size());
      std::vector<std::uint8_t> occluded(rays.size());
      world.intersect(rays, hits);
      world.occluded(rays, occluded);
      std::size_t misses = 0, other_instance = 0;
      for (std::size_t r = 0; r < rays.size(); ++r) {
        misses += !hits[r].is_hit() + !occluded[r];
        other_instance += hits[r].is_hit() && hits[r].inst != 70 + i;
      }
      EXPECT_EQ(misses, 0u) << GetParam() << " on the instance " << placement.name << ", rays from "
                            << (inside ? "inside" : "outside");
      EXPECT_EQ(other_instance, 0u) << GetParam() << " on the instance " << placement.name;
    }
  }
  EXPECT_EQ(total_rays, 4 * rays_per_set);
}

INSTANTIATE_TEST_SUITE_P(EveryAccelerator, SceneLeakTest, ::testing::ValuesIn(accelerator_names()),
                         test::accel_param_name);

// Closed: every edge, taken by its two end positions (not indices), belongs
// to exactly two triangles.
bool is_closed(const TriangleMesh& mesh) {
  std::map<std::array<float, 6>, int> edge_uses;
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    const TriangleVertices t = mesh.vertices(i);
    const Vec3f corners[3] = {t.v0, t.v1, t.v2};
    for (int e = 0; e < 3; ++e) {
      Vec3f a = corners[e], b = corners[(e + 1) % 3];
      if (std::tie(b.x, b.y, b.z) < std::tie(a.x, a.y, a.z)) std::swap(a, b);
      ++edge_uses[{a.x, a.y, a.z, b.x, b.y, b.z}];
    }
  }
  for (const auto& [edge, uses] : edge_uses)
    if (uses != 2) return false;
  return true;
}

// The winding number of the closed mesh around p, in double: the sum of the
// triangles' signed solid angles over 4 pi (Van Oosterom and Strackee 1983,
// "The solid angle of a plane triangle"), about +-1 inside and 0 outside.
// Independent of any ray-triangle test.
double winding_number(const TriangleMesh& mesh, Vec3f p) {
  double total = 0;
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    const TriangleVertices t = mesh.vertices(i);
    double a[3] = {double(t.v0.x) - p.x, double(t.v0.y) - p.y, double(t.v0.z) - p.z};
    double b[3] = {double(t.v1.x) - p.x, double(t.v1.y) - p.y, double(t.v1.z) - p.z};
    double c[3] = {double(t.v2.x) - p.x, double(t.v2.y) - p.y, double(t.v2.z) - p.z};
    auto dot3 = [](const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
    const double la = std::sqrt(dot3(a, a)), lb = std::sqrt(dot3(b, b)), lc = std::sqrt(dot3(c, c));
    const double triple = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                          a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double denominator = la * lb * lc + dot3(a, b) * lc + dot3(b, c) * la + dot3(c, a) * lb;
    total += 2.0 * std::atan2(triple, denominator);
  }
  return total / (4.0 * 3.14159265358979323846);
}

// Points just beside sampled triangles, kept where the winding number says
// they are inside: spread over the whole (non-convex) interior.
std::vector<Vec3f> interior_points(const TriangleMesh& mesh, std::size_t wanted) {
  std::vector<Vec3f> points;
  for (std::size_t k = 0; k < 4 * wanted && points.size() < wanted; ++k) {
    const TriangleVertices t = mesh.vertices((k * 7919) % mesh.triangle_count());
    const Vec3f centroid = (t.v0 + t.v1 + t.v2) / 3.0f;
    const Vec3f n = cross(t.v1 - t.v0, t.v2 - t.v0);
    const Vec3f step = normalize(n) * (0.3f * std::sqrt(length(n)));  // about a third of the triangle's size
    for (const Vec3f candidate : {centroid - step, centroid + step}) {
      if (std::abs(winding_number(mesh, candidate)) > 0.9) {
        points.push_back(candidate);
        break;
      }
    }
  }
  return points;
}

// The real closed meshes of scripts/fetch-meshes.sh, where downloaded: all
// three are closed (checked again here) and consistently wound.
class RealMeshLeakTest : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(RealMeshLeakTest, ClosedRealMeshNeverLeaks) {
  const auto& [file, accel_name] = GetParam();
  const std::filesystem::path path = std::filesystem::path(RTACCEL_TEST_MESH_DIR) / file;
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path.string() << " not found (scripts/fetch-meshes.sh cache/meshes downloads it)";
  LeakCase scene{file, io::import_mesh(path), {}, 0.0f, 0.0f};
  ASSERT_GT(scene.mesh.triangle_count(), 1000u);
  ASSERT_EQ(scene.mesh.validate().valid, scene.mesh.triangle_count()) << file;
  ASSERT_TRUE(is_closed(scene.mesh)) << file << " is not closed: some edge is not shared by exactly two triangles";
  const Aabb bounds = scene.mesh.bounds();
  scene.outer_radius = 2.0f * length(bounds.extent());  // every outside origin is beyond the box
  scene.interior_points = interior_points(scene.mesh, 48);
  ASSERT_GE(scene.interior_points.size(), 16u) << file;

  const bool naive = accel_name == "naive";
  const std::size_t rays_per_set = naive ? 500 : 100000;
  std::mt19937 rng(7);
  auto accel = test::build(scene.mesh, accel_name, 0);
  const std::vector<Vec3f> targets = surface_targets(scene.mesh, rays_per_set, rng);
  std::size_t total_rays = 0, total_misses = 0;
  for (bool inside : {true, false}) {
    const std::vector<Ray> rays = leak_rays(scene, targets, rng, inside);
    total_rays += rays.size();
    const std::size_t misses = count_misses(*accel, rays);
    total_misses += misses;
    EXPECT_EQ(misses, 0u) << accel_name << " on " << file << ", rays from " << (inside ? "inside" : "outside");
  }
  std::printf("[ figures  ] %s %s: %zu rays (closest and any hit each), %zu misses, %zu interior points\n",
              file.c_str(), accel_name.c_str(), total_rays, total_misses, scene.interior_points.size());
}

INSTANTIATE_TEST_SUITE_P(
    FetchedMeshes, RealMeshLeakTest,
    ::testing::Combine(::testing::Values("bunny00.off", "armadillo.off", "refined_elephant.off"),
                       ::testing::ValuesIn(accelerator_names())),
    [](const auto& test_info) {
      std::string name = std::get<0>(test_info.param) + "_" + std::get<1>(test_info.param);
      for (char& c : name)
        if (c == '-' || c == '.') c = '_';
      return name;
    });

}  // namespace
}  // namespace rtaccel
