// Procedural scenes: counts, placement, determinism and the spec parser.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::gen {
namespace {

Vec3f centroid(const TriangleMesh& mesh, std::size_t i) {
  const auto& tri = mesh.indices[i];
  return (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0f;
}

bool same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  return a.positions == b.positions && a.indices == b.indices;
}

// Fraction of the cells of a res^3 grid over the unit cube holding no centroid.
double empty_cell_fraction(const TriangleMesh& mesh, int res) {
  std::vector<char> occupied(std::size_t(res) * res * res, 0);
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    const Vec3f c = centroid(mesh, i);
    auto cell = [res](float x) { return std::clamp(int(x * float(res)), 0, res - 1); };
    occupied[(std::size_t(cell(c.z)) * res + cell(c.y)) * res + cell(c.x)] = 1;
  }
  std::size_t empty = 0;
  for (char o : occupied) empty += o == 0;
  return double(empty) / double(occupied.size());
}

double mean_edge(const TriangleMesh& mesh) {
  double sum = 0;
  for (const auto& tri : mesh.indices) {
    for (int e = 0; e < 3; ++e) {
      sum += length(mesh.positions[tri[(e + 1) % 3]] - mesh.positions[tri[e]]);
    }
  }
  return sum / (3.0 * double(mesh.triangle_count()));
}

void expect_all_valid(const TriangleMesh& mesh, std::size_t count) {
  EXPECT_EQ(mesh.triangle_count(), count);
  EXPECT_EQ(mesh.positions.size(), 3 * count);
  const MeshValidation check = mesh.validate();
  EXPECT_EQ(check.valid, count);
}

void expect_centroids_in_unit_cube(const TriangleMesh& mesh) {
  const float tolerance = 1e-6f;  // the vertex mean is rounded
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    const Vec3f c = centroid(mesh, i);
    for (int axis = 0; axis < 3; ++axis) {
      ASSERT_GE(c[axis], -tolerance) << "triangle " << i;
      ASSERT_LE(c[axis], 1.0f + tolerance) << "triangle " << i;
    }
  }
}

TEST(UniformTriangles, CountsAndValidity) {
  expect_all_valid(uniform_triangles(1, 1), 1);
  expect_all_valid(uniform_triangles(5000, 3), 5000);
  expect_all_valid(uniform_triangles(0, 1), 0);
}

TEST(UniformTriangles, CentroidsFillTheUnitCubeEvenly) {
  const std::size_t n = 8000;
  const TriangleMesh mesh = uniform_triangles(n, 11);
  expect_centroids_in_unit_cube(mesh);
  // Each octant expects n/8 = 1000 centroids, standard deviation about 30.
  std::array<int, 8> octants{};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f c = centroid(mesh, i);
    ++octants[(c.x >= 0.5f) + 2 * (c.y >= 0.5f) + 4 * (c.z >= 0.5f)];
  }
  for (int count : octants) {
    EXPECT_GT(count, 850);
    EXPECT_LT(count, 1150);
  }
}

TEST(UniformTriangles, EdgesAreAboutHalfTheCentroidSpacing) {
  for (std::size_t n : {std::size_t(1000), std::size_t(64000)}) {
    const double spacing = 1.0 / std::cbrt(double(n));
    const double edge = mean_edge(uniform_triangles(n, 2));
    EXPECT_GT(edge, 0.4 * spacing) << n;
    EXPECT_LT(edge, 0.6 * spacing) << n;
  }
}

TEST(UniformTriangles, DeterministicPerSeed) {
  EXPECT_TRUE(same_mesh(uniform_triangles(1000, 5), uniform_triangles(1000, 5)));
  EXPECT_FALSE(same_mesh(uniform_triangles(1000, 5), uniform_triangles(1000, 6)));
  // The first triangles do not depend on how many follow.
  const TriangleMesh small = uniform_triangles(10, 5), large = uniform_triangles(1000, 5);
  EXPECT_EQ(small.indices[0], large.indices[0]);
}

TEST(ClusteredTriangles, CountsValidityAndPlacement) {
  const TriangleMesh mesh = clustered_triangles(20000, 4);
  expect_all_valid(mesh, 20000);
  expect_centroids_in_unit_cube(mesh);
  expect_all_valid(clustered_triangles(1, 4), 1);
  expect_all_valid(clustered_triangles(0, 4), 0);
}

TEST(ClusteredTriangles, AreClumpedUnlikeUniform) {
  // On a 10^3 grid, 20000 uniform centroids leave almost no cell empty
  // (expected 20 per cell); 16 tight clusters leave most of the cube empty.
  const double uniform_empty = empty_cell_fraction(uniform_triangles(20000, 4), 10);
  const double clustered_empty = empty_cell_fraction(clustered_triangles(20000, 4), 10);
  EXPECT_LT(uniform_empty, 0.01);
  EXPECT_GT(clustered_empty, 0.4);
}

TEST(ClusteredTriangles, SmallerThanUniform) {
  EXPECT_LT(mean_edge(clustered_triangles(8000, 1)), 0.7 * mean_edge(uniform_triangles(8000, 1)));
}

TEST(ClusteredTriangles, DeterministicPerSeed) {
  EXPECT_TRUE(same_mesh(clustered_triangles(1000, 5), clustered_triangles(1000, 5)));
  EXPECT_FALSE(same_mesh(clustered_triangles(1000, 5), clustered_triangles(1000, 6)));
  EXPECT_FALSE(same_mesh(clustered_triangles(1000, 5), uniform_triangles(1000, 5)));
}

TEST(SceneSpec, RecognisesKnownPrefixesOnly) {
  EXPECT_TRUE(is_scene_spec("uniform:10"));
  EXPECT_TRUE(is_scene_spec("clustered:10:3"));
  EXPECT_TRUE(is_scene_spec("uniform:"));  // a spec, if a malformed one
  EXPECT_FALSE(is_scene_spec("uniform"));
  EXPECT_FALSE(is_scene_spec("Uniform:10"));
  EXPECT_FALSE(is_scene_spec("mesh.obj"));
  EXPECT_FALSE(is_scene_spec("scan:2024.ply"));
  EXPECT_FALSE(is_scene_spec("data/uniform:10.obj"));
  EXPECT_FALSE(is_scene_spec(""));
}

TEST(SceneSpec, AcceptedForms) {
  EXPECT_TRUE(same_mesh(load_mesh("uniform:100"), uniform_triangles(100, 1)));
  EXPECT_TRUE(same_mesh(load_mesh("uniform:100:7"), uniform_triangles(100, 7)));
  EXPECT_TRUE(same_mesh(load_mesh("uniform:0100:007"), uniform_triangles(100, 7)));
  EXPECT_TRUE(same_mesh(load_mesh("clustered:50"), clustered_triangles(50, 1)));
  EXPECT_TRUE(same_mesh(load_mesh("clustered:50:0"), clustered_triangles(50, 0)));
  EXPECT_TRUE(same_mesh(load_mesh("uniform:3:18446744073709551615"),
                        uniform_triangles(3, UINT64_MAX)));
}

TEST(SceneSpec, RejectedFormsNameTheSpec) {
  for (const std::string spec :
       {"uniform:", "uniform:abc", "uniform:-5", "uniform:+5", "uniform: 5", "uniform:5 ",
        "uniform:0", "uniform:0x10", "uniform:1e3", "uniform:10:x", "uniform:10:", "uniform:10:-1",
        "uniform:10:1:2", "uniform:99999999999", "uniform:50000001",
        "uniform:10:18446744073709551616", "uniform:10:99999999999999999999999", "clustered:",
        "clustered:abc", "clustered::3"}) {
    try {
      load_mesh(spec);
      ADD_FAILURE() << "accepted \"" << spec << "\"";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("\"" + spec + "\""), std::string::npos)
          << "message does not name the spec: " << e.what();
    }
  }
}

TEST(SceneSpec, OtherNamesArePaths) {
  // A name with ':' that is no spec goes to the importer, which reports the file.
  EXPECT_THROW(load_mesh("no-such-dir/scan:2024.obj"), io::IoError);
  EXPECT_THROW(load_mesh("no-such-mesh.obj"), io::IoError);
}

}  // namespace
}  // namespace rtaccel::gen
