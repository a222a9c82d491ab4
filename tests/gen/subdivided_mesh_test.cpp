// Midpoint subdivision and the "subdivided:LEVELS:FILE" spec
// (rtaccel/gen/subdivided_mesh.hpp).
#include "rtaccel/gen/subdivided_mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/io_error.hpp"

namespace {

using rtaccel::TriangleMesh;
using rtaccel::Vec3f;
using rtaccel::gen::is_scene_spec;
using rtaccel::gen::is_subdivided_mesh_spec;
using rtaccel::gen::load_mesh;
using rtaccel::gen::parse_subdivided_mesh_spec;
using rtaccel::gen::subdivide;
using rtaccel::gen::subdivided_mesh;

double triangle_area(const TriangleMesh& mesh, std::size_t i) {
  const auto [a, b, c] = mesh.vertices(i);
  const double ux = double(b.x) - a.x, uy = double(b.y) - a.y, uz = double(b.z) - a.z;
  const double vx = double(c.x) - a.x, vy = double(c.y) - a.y, vz = double(c.z) - a.z;
  const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  return 0.5 * std::sqrt(nx * nx + ny * ny + nz * nz);
}

double total_area(const TriangleMesh& mesh) {
  double sum = 0.0;
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) sum += triangle_area(mesh, i);
  return sum;
}

// The unnormalised normal of triangle i, in double.
std::array<double, 3> normal(const TriangleMesh& mesh, std::size_t i) {
  const auto [a, b, c] = mesh.vertices(i);
  const double ux = double(b.x) - a.x, uy = double(b.y) - a.y, uz = double(b.z) - a.z;
  const double vx = double(c.x) - a.x, vy = double(c.y) - a.y, vz = double(c.z) - a.z;
  return {uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
}

using Point = std::tuple<float, float, float>;
Point point(Vec3f p) { return {p.x, p.y, p.z}; }

// The unit cube [0, 1]^3 as 12 triangles over 8 shared vertices, wound
// counter-clockwise seen from outside.
TriangleMesh unit_cube() {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) mesh.positions.push_back({float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
  // Each face as a quad (v0, v1, v2, v3), counter-clockwise from outside.
  const std::array<std::array<std::uint32_t, 4>, 6> quads = {{
      {0, 2, 3, 1},  // z = 0
      {4, 5, 7, 6},  // z = 1
      {0, 1, 5, 4},  // y = 0
      {2, 6, 7, 3},  // y = 1
      {0, 4, 6, 2},  // x = 0
      {1, 3, 7, 5},  // x = 1
  }};
  for (const auto& q : quads) {
    mesh.indices.push_back({q[0], q[1], q[2]});
    mesh.indices.push_back({q[0], q[2], q[3]});
  }
  return mesh;
}

// How many triangles use each directed edge.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed_edges(const TriangleMesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : mesh.indices) {
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  }
  return edges;
}

// Every edge shared by exactly two triangles, once in each direction (closed
// and consistently oriented).
void expect_closed(const TriangleMesh& mesh) {
  const auto edges = directed_edges(mesh);
  for (const auto& [edge, count] : edges) {
    EXPECT_EQ(count, 1) << "edge " << edge.first << "-" << edge.second;
    const auto reverse = edges.find({edge.second, edge.first});
    ASSERT_NE(reverse, edges.end()) << "edge " << edge.first << "-" << edge.second << " has one triangle";
    EXPECT_EQ(reverse->second, 1);
  }
}

TEST(Subdivide, OneTriangleBecomesFourOverCornersAndMidpoints) {
  TriangleMesh mesh;
  mesh.positions = {{0.0f, 0.0f, 0.0f}, {4.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 1.0f}};
  mesh.indices = {{0, 1, 2}};
  const TriangleMesh out = subdivide(mesh, 1);
  ASSERT_EQ(out.triangle_count(), 4u);
  ASSERT_EQ(out.positions.size(), 6u);
  // The corners first, unchanged, then the three midpoints.
  const std::set<Point> expected = {point({0, 0, 0}), point({4, 0, 0}),    point({0, 2, 1}),
                                    point({2, 0, 0}), point({2, 1, 0.5f}), point({0, 1, 0.5f})};
  std::set<Point> used;
  for (std::size_t i = 0; i < out.triangle_count(); ++i) {
    for (int k = 0; k < 3; ++k) used.insert(point(out.positions[out.indices[i][k]]));
  }
  EXPECT_EQ(used, expected);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(point(out.positions[k]), point(mesh.positions[k]));

  // Four congruent quarters (all the same area) that add up to the original.
  const double area = triangle_area(mesh, 0);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(triangle_area(out, i), area / 4.0);
  EXPECT_DOUBLE_EQ(total_area(out), area);
  // Wound like the original: every child's normal points the same way.
  const auto n = normal(mesh, 0);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto m = normal(out, i);
    EXPECT_GT(n[0] * m[0] + n[1] * m[1] + n[2] * m[2], 0.0) << "child " << i;
  }
  // The middle child is the triangle of the three midpoints.
  const std::set<Point> middle = {point(out.positions[out.indices[3][0]]), point(out.positions[out.indices[3][1]]),
                                  point(out.positions[out.indices[3][2]])};
  EXPECT_EQ(middle, (std::set<Point>{point({2, 0, 0}), point({2, 1, 0.5f}), point({0, 1, 0.5f})}));
}

TEST(Subdivide, ClosedCubeStaysClosedAtLevelTwo) {
  const TriangleMesh cube = unit_cube();
  ASSERT_EQ(cube.triangle_count(), 12u);
  expect_closed(cube);
  const TriangleMesh out = subdivide(cube, 2);
  EXPECT_EQ(out.triangle_count(), 192u);
  // Shared midpoints: V - E + F = 2 with V = 8 + 18 + 72 = 98, F = 192, E = 288.
  EXPECT_EQ(out.positions.size(), 98u);
  EXPECT_EQ(directed_edges(out).size(), 2u * 288u);
  expect_closed(out);
  // Midpoints of [0, 1] coordinates are exact: the area is exactly 6.
  EXPECT_DOUBLE_EQ(total_area(out), 6.0);
  for (std::size_t i = 0; i < out.triangle_count(); ++i) EXPECT_DOUBLE_EQ(triangle_area(out, i), 1.0 / 32.0);
  // Every vertex stays on the cube's surface.
  for (const Vec3f& p : out.positions) {
    const bool on_face = p.x == 0 || p.x == 1 || p.y == 0 || p.y == 1 || p.z == 0 || p.z == 1;
    EXPECT_TRUE(on_face);
  }
}

TEST(Subdivide, AreaIsPreservedOnACurvedClosedMesh) {
  const TriangleMesh sphere = rtaccel::gen::displaced_sphere(6);
  const double area = total_area(sphere);
  for (unsigned levels = 1; levels <= 3; ++levels) {
    const TriangleMesh out = subdivide(sphere, levels);
    EXPECT_EQ(out.triangle_count(), sphere.triangle_count() << (2 * levels));
    EXPECT_NEAR(total_area(out), area, 1e-5 * area) << "levels " << levels;
    expect_closed(out);
  }
  // Flat subdivision: each child lies in its parent's plane, so every
  // parent's area is its children's sum.
  const TriangleMesh one = subdivide(sphere, 1);
  for (std::size_t i = 0; i < sphere.triangle_count(); ++i) {
    const double children = triangle_area(one, 4 * i) + triangle_area(one, 4 * i + 1) +
                            triangle_area(one, 4 * i + 2) + triangle_area(one, 4 * i + 3);
    ASSERT_NEAR(children, triangle_area(sphere, i), 1e-5 * triangle_area(sphere, i));
  }
}

TEST(Subdivide, LevelZeroIsTheInputAndLevelsCompose) {
  const TriangleMesh cube = unit_cube();
  const TriangleMesh zero = subdivide(cube, 0);
  EXPECT_EQ(zero.indices, cube.indices);
  EXPECT_EQ(zero.positions.size(), cube.positions.size());
  const TriangleMesh twice = subdivide(subdivide(cube, 1), 1);
  const TriangleMesh two = subdivide(cube, 2);
  EXPECT_EQ(two.indices, twice.indices);
  ASSERT_EQ(two.positions.size(), twice.positions.size());
  for (std::size_t i = 0; i < two.positions.size(); ++i) EXPECT_EQ(point(two.positions[i]), point(twice.positions[i]));
}

TEST(Subdivide, TriangleSoupGetsOwnMidpointsAndDegenerateEdgesKeepTheirVertex) {
  // Two triangles sharing an edge by position only: nothing is welded.
  TriangleMesh soup;
  soup.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  soup.indices = {{0, 1, 2}, {3, 5, 4}};
  const TriangleMesh out = subdivide(soup, 1);
  EXPECT_EQ(out.triangle_count(), 8u);
  EXPECT_EQ(out.positions.size(), 12u);
  // A triangle with a repeated index: the edge (a, a) has midpoint a.
  TriangleMesh degenerate;
  degenerate.positions = {{0, 0, 0}, {1, 0, 0}};
  degenerate.indices = {{0, 0, 1}};
  const TriangleMesh d = subdivide(degenerate, 1);
  EXPECT_EQ(d.triangle_count(), 4u);
  EXPECT_EQ(d.positions.size(), 3u);  // one new vertex, the midpoint of 0-1
}

TEST(Subdivide, RefusesBadInput) {
  TriangleMesh bad;
  bad.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  bad.indices = {{0, 1, 3}};
  EXPECT_THROW(subdivide(bad, 1), std::invalid_argument);
  EXPECT_THROW(subdivide(unit_cube(), 7), std::invalid_argument);
}

TEST(SubdividedMeshSpec, Recognition) {
  EXPECT_TRUE(is_subdivided_mesh_spec("subdivided:2:cache/meshes/bunny00.off"));
  EXPECT_TRUE(is_subdivided_mesh_spec("subdivided:"));  // a spec, if a malformed one
  EXPECT_FALSE(is_subdivided_mesh_spec("subdivided"));
  EXPECT_FALSE(is_subdivided_mesh_spec("subdivided.off"));
  EXPECT_FALSE(is_subdivided_mesh_spec("Subdivided:1:x.off"));
  EXPECT_FALSE(is_subdivided_mesh_spec("meshes/subdivided:1:x.off"));
  EXPECT_TRUE(is_scene_spec("subdivided:1:x.off"));
}

TEST(SubdividedMeshSpec, Parsing) {
  auto spec = parse_subdivided_mesh_spec("subdivided:3:cache/meshes/bunny00.off");
  EXPECT_EQ(spec.levels, 3u);
  EXPECT_EQ(spec.file, "cache/meshes/bunny00.off");
  spec = parse_subdivided_mesh_spec("subdivided:0:uniform:10:7");  // FILE may hold colons
  EXPECT_EQ(spec.levels, 0u);
  EXPECT_EQ(spec.file, "uniform:10:7");
  spec = parse_subdivided_mesh_spec("subdivided:006:a:b.ply");
  EXPECT_EQ(spec.levels, 6u);
  EXPECT_EQ(spec.file, "a:b.ply");
}

TEST(SubdividedMeshSpec, LoadsAnySceneAsItsBase) {
  const TriangleMesh sphere = rtaccel::gen::displaced_sphere(3);
  const TriangleMesh out = load_mesh("subdivided:2:sphere:3");
  EXPECT_EQ(out.triangle_count(), 180u * 16u);
  EXPECT_EQ(out.indices, subdivide(sphere, 2).indices);
  EXPECT_EQ(subdivided_mesh("subdivided:1:uniform:100:5").triangle_count(), 400u);
  EXPECT_EQ(subdivided_mesh("subdivided:0:uniform:100").indices, rtaccel::gen::uniform_triangles(100, 1).indices);
  // Nested specs multiply.
  EXPECT_EQ(load_mesh("subdivided:1:subdivided:1:sphere:3").indices, out.indices);
}

// The message of the std::invalid_argument that `spec` throws ("" if none).
std::string error_of(const std::string& spec) {
  try {
    subdivided_mesh(spec);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(SubdividedMeshSpec, BadSpecsThrowClearMessages) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"subdivided:", "missing LEVELS"},
      {"subdivided::x.off", "missing LEVELS"},
      {"subdivided:x:cache/meshes/bunny00.off", "LEVELS must be a decimal integer, got \"x\""},
      {"subdivided:-1:x.off", "LEVELS must be a decimal integer"},
      {"subdivided:1.5:x.off", "LEVELS must be a decimal integer"},
      {"subdivided: 1:x.off", "LEVELS must be a decimal integer"},
      {"subdivided:7:x.off", "LEVELS out of range, got 7"},
      {"subdivided:10:x.off", "LEVELS out of range"},
      {"subdivided:99999999999999999999999:x.off", "LEVELS out of range"},
      {"subdivided:2", "missing FILE"},
      {"subdivided:2:", "missing FILE"},
      {"subdivided:1:uniform:abc", "bad scene spec \"uniform:abc\""},  // the inner spec's own error
  };
  for (const auto& [spec, message] : cases) {
    const std::string error = error_of(spec);
    EXPECT_NE(error.find(message), std::string::npos) << spec << " gave: " << error;
    if (spec.find("uniform") == std::string::npos) {
      EXPECT_NE(error.find("bad scene spec \"" + spec + "\""), std::string::npos) << error;
      EXPECT_NE(error.find("subdivided:LEVELS:FILE"), std::string::npos) << error;
    }
  }
  EXPECT_THROW(load_mesh("subdivided:7:x.off"), std::invalid_argument);
}

TEST(SubdividedMeshSpec, RefusesMoreThan2To28TrianglesBeforeSubdividing) {
  // 70,000 x 4^6 = 286,720,000 > 2^28 = 268,435,456; 65,536 x 4^6 = 2^28 is allowed
  // (but not built here).
  const std::string error = error_of("subdivided:6:uniform:70000");
  EXPECT_NE(error.find("70000 triangles"), std::string::npos) << error;
  EXPECT_NE(error.find("2^28"), std::string::npos) << error;
  EXPECT_THROW(subdivide(rtaccel::gen::uniform_triangles(70000, 1), 6), std::invalid_argument);
}

TEST(SubdividedMeshSpec, MissingFileIsAnIoErrorNamingFileAndSpec) {
  try {
    subdivided_mesh("subdivided:2:no-such-dir/no-such-mesh.off");
    FAIL() << "no exception";
  } catch (const rtaccel::io::IoError& error) {
    const std::string message = error.what();
    EXPECT_EQ(error.file().string(), "no-such-dir/no-such-mesh.off");
    EXPECT_TRUE(message.starts_with("no-such-dir/no-such-mesh.off: ")) << message;
    EXPECT_NE(message.find("scene spec \"subdivided:2:no-such-dir/no-such-mesh.off\""), std::string::npos)
        << message;
  }
}

}  // namespace
