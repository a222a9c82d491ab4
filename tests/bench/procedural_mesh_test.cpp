// The displaced sphere behind "sphere[:SUBDIVISIONS]": closed (every edge of
// exactly two triangles, consistently oriented), outward facing, >= 1M
// triangles by default, deterministic, and its spec is parsed strictly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/mesh.hpp"

namespace {

using rtaccel::TriangleMesh;
using rtaccel::gen::displaced_sphere;

struct Closure {
  std::size_t edges = 0;
  std::size_t edges_not_shared_by_two = 0;  // undirected edges with a count other than 2
  std::size_t directed_duplicates = 0;      // a directed edge used twice: inconsistent orientation
  std::size_t unreferenced_vertices = 0;
};

// Sorts all directed edges (a -> b) as 64-bit keys, then counts each
// undirected edge's triangles and each directed edge's uses.
Closure check_closure(const TriangleMesh& mesh) {
  std::vector<std::uint64_t> directed;
  directed.reserve(mesh.indices.size() * 3);
  std::vector<std::uint8_t> used(mesh.positions.size(), 0);
  for (const auto& tri : mesh.indices) {
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t a = tri[k], b = tri[(k + 1) % 3];
      directed.push_back(a << 32 | b);
      used[a] = 1;
    }
  }
  Closure result;
  result.unreferenced_vertices = std::size_t(std::count(used.begin(), used.end(), 0));
  std::vector<std::uint64_t> undirected(directed.size());
  std::transform(directed.begin(), directed.end(), undirected.begin(), [](std::uint64_t key) {
    const std::uint64_t a = key >> 32, b = key & 0xFFFFFFFFu;
    return std::min(a, b) << 32 | std::max(a, b);
  });
  std::sort(directed.begin(), directed.end());
  for (std::size_t i = 1; i < directed.size(); ++i) result.directed_duplicates += directed[i] == directed[i - 1];
  std::sort(undirected.begin(), undirected.end());
  for (std::size_t i = 0; i < undirected.size();) {
    std::size_t j = i;
    while (j < undirected.size() && undirected[j] == undirected[i]) ++j;
    ++result.edges;
    if (j - i != 2) ++result.edges_not_shared_by_two;
    i = j;
  }
  return result;
}

// Signed volume by the divergence theorem: positive for outward-facing triangles.
double signed_volume(const TriangleMesh& mesh) {
  double volume = 0;
  for (const auto& tri : mesh.indices) {
    const auto& a = mesh.positions[tri[0]];
    const auto& b = mesh.positions[tri[1]];
    const auto& c = mesh.positions[tri[2]];
    volume += (double(a.x) * (double(b.y) * c.z - double(b.z) * c.y) - double(a.y) * (double(b.x) * c.z - double(b.z) * c.x) +
               double(a.z) * (double(b.x) * c.y - double(b.y) * c.x)) /
              6.0;
  }
  return volume;
}

TEST(ProceduralMesh, SmallSubdivisionsAreClosedAndOriented) {
  for (unsigned n : {1u, 2u, 3u, 4u, 7u, 16u}) {
    SCOPED_TRACE("subdivisions " + std::to_string(n));
    const TriangleMesh mesh = displaced_sphere(n);
    EXPECT_EQ(mesh.triangle_count(), rtaccel::gen::sphere_triangle_count(n));
    EXPECT_EQ(mesh.positions.size(), 10u * n * n + 2u);
    const Closure closure = check_closure(mesh);
    EXPECT_EQ(closure.edges_not_shared_by_two, 0u);
    EXPECT_EQ(closure.directed_duplicates, 0u);
    EXPECT_EQ(closure.unreferenced_vertices, 0u);
    // Euler: V - E + F = 2 for a sphere.
    EXPECT_EQ(std::int64_t(mesh.positions.size()) - std::int64_t(closure.edges) + std::int64_t(mesh.triangle_count()), 2);
    EXPECT_EQ(mesh.validate().valid, mesh.triangle_count());
    EXPECT_GT(signed_volume(mesh), 0.0);
  }
}

TEST(ProceduralMesh, DefaultHasAMillionTrianglesAndIsClosed) {
  const TriangleMesh mesh = displaced_sphere();
  EXPECT_GE(mesh.triangle_count(), 1'000'000u);
  EXPECT_EQ(mesh.triangle_count(), rtaccel::gen::sphere_triangle_count(rtaccel::gen::kDefaultSphereSubdivisions));
  const Closure closure = check_closure(mesh);
  EXPECT_EQ(closure.edges, mesh.triangle_count() * 3 / 2);
  EXPECT_EQ(closure.edges_not_shared_by_two, 0u);
  EXPECT_EQ(closure.directed_duplicates, 0u);
  EXPECT_EQ(closure.unreferenced_vertices, 0u);
  EXPECT_EQ(mesh.validate().valid, mesh.triangle_count());
  // Radius between about 0.845 and 1.155: the volume lies between those spheres'.
  const double volume = signed_volume(mesh);
  const double unit = 4.0 / 3.0 * 3.14159265358979;
  EXPECT_GT(volume, unit * std::pow(0.84, 3));
  EXPECT_LT(volume, unit * std::pow(1.16, 3));
  // The displacement is real: the radius varies.
  float r_min = 10, r_max = 0;
  for (const auto& p : mesh.positions) {
    const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    r_min = std::min(r_min, r);
    r_max = std::max(r_max, r);
  }
  EXPECT_GT(r_max - r_min, 0.1f);
  EXPECT_GT(r_min, 0.8f);
  EXPECT_LT(r_max, 1.2f);
}

TEST(ProceduralMesh, Deterministic) {
  const TriangleMesh a = displaced_sphere(20), b = displaced_sphere(20);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.positions, b.positions);
}

TEST(ProceduralMesh, Spec) {
  using rtaccel::gen::is_procedural_mesh_spec;
  using rtaccel::gen::procedural_mesh;
  EXPECT_TRUE(is_procedural_mesh_spec("sphere"));
  EXPECT_TRUE(is_procedural_mesh_spec("sphere:3"));
  EXPECT_FALSE(is_procedural_mesh_spec("spheres"));
  EXPECT_FALSE(is_procedural_mesh_spec("sphere.off"));
  EXPECT_FALSE(is_procedural_mesh_spec("uniform:10"));
  EXPECT_EQ(procedural_mesh("sphere:3").triangle_count(), 180u);
  for (const char* bad : {"sphere:", "sphere:0", "sphere:x", "sphere:-3", "sphere:3:4", "sphere:1501",
                          "sphere:99999999999999999999999", "spheres"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(procedural_mesh(bad), std::invalid_argument);
  }
  EXPECT_THROW(displaced_sphere(0), std::invalid_argument);
}

}  // namespace
