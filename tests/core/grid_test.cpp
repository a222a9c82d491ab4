// The uniform grid's pieces against independent answers.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/grid/triangle_box_overlap.hpp"
#include "rtaccel/grid/uniform_grid.hpp"
#include "test_support.hpp"

namespace rtaccel::grid {
namespace {

struct DVec {
  double x, y, z;
  double operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
};

// Independent oracle: clip the triangle against the six slabs of the box
// (Sutherland-Hodgman, in double); they overlap when anything survives.
bool overlap_by_clipping(Vec3f a, Vec3f b, Vec3f c, Vec3f lo, Vec3f hi) {
  std::vector<DVec> polygon = {{a.x, a.y, a.z}, {b.x, b.y, b.z}, {c.x, c.y, c.z}};
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const double plane = side == 0 ? lo[axis] : hi[axis];
      auto inside = [&](const DVec& p) { return side == 0 ? p[axis] >= plane : p[axis] <= plane; };
      std::vector<DVec> clipped;
      for (std::size_t i = 0; i < polygon.size(); ++i) {
        const DVec& p = polygon[i];
        const DVec& q = polygon[(i + 1) % polygon.size()];
        if (inside(p)) clipped.push_back(p);
        if (inside(p) != inside(q)) {
          const double s = (plane - p[axis]) / (q[axis] - p[axis]);
          clipped.push_back({p.x + s * (q.x - p.x), p.y + s * (q.y - p.y), p.z + s * (q.z - p.z)});
        }
      }
      polygon = clipped;
      if (polygon.empty()) return false;
    }
  }
  return true;
}

TEST(TriangleBoxOverlap, AgreesWithClippingOracle) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> coordinate(-2.0f, 2.0f);
  const Vec3f lo{-0.5f, -0.5f, -0.5f}, hi{0.5f, 0.5f, 0.5f};
  int overlapping = 0, disagreements = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3f a{coordinate(rng), coordinate(rng), coordinate(rng)};
    const Vec3f b = a + Vec3f{coordinate(rng), coordinate(rng), coordinate(rng)} * 0.5f;
    const Vec3f c = a + Vec3f{coordinate(rng), coordinate(rng), coordinate(rng)} * 0.5f;
    const bool expected = overlap_by_clipping(a, b, c, lo, hi);
    const bool actual = triangle_overlaps_box(a, b, c, {0, 0, 0}, {0.5f, 0.5f, 0.5f});
    overlapping += expected;
    disagreements += expected != actual;
  }
  EXPECT_GT(overlapping, 1000);  // the sample exercises both answers
  EXPECT_EQ(disagreements, 0);
}

TEST(TriangleBoxOverlap, ClassicSeparatingCases) {
  const Vec3f center{0, 0, 0}, half{1, 1, 1};
  // Only an edge-cross-product axis separates this one: its bounds overlap the box.
  // The hypotenuse x + y = 3 passes beyond the corner (1, 1), where x + y = 2.
  EXPECT_FALSE(triangle_overlaps_box({0.5f, 2.5f, 0}, {2.5f, 0.5f, 0}, {2.5f, 2.5f, 0}, center, half));
  // A big triangle slicing through the middle, with no vertex inside.
  EXPECT_TRUE(triangle_overlaps_box({-10, -10, 0}, {10, -10, 0}, {0, 10, 0}, center, half));
  // Touching a face exactly counts.
  EXPECT_TRUE(triangle_overlaps_box({1, 0, 0}, {2, 0, 0}, {2, 1, 0}, center, half));
  // Plane separates: a triangle tilted past the corner.
  EXPECT_FALSE(triangle_overlaps_box({3, 0, 0}, {0, 3, 0}, {0, 0, 3.5f}, center, half));
}

TEST(GridResolution, FollowsLambdaAndFlatAxes) {
  const Aabb cube{{0, 0, 0}, {1, 1, 1}};
  auto cells = choose_resolution(cube, 8000, 1.0f, 1u << 24);
  EXPECT_EQ(cells, (std::array<int, 3>{20, 20, 20}));
  cells = choose_resolution(cube, 1000, 8.0f, 1u << 24);
  EXPECT_EQ(cells, (std::array<int, 3>{20, 20, 20}));
  const Aabb slab{{0, 0, 0}, {4, 1, 0}};
  cells = choose_resolution(slab, 400, 1.0f, 1u << 24);
  EXPECT_EQ(cells, (std::array<int, 3>{40, 10, 1}));
  cells = choose_resolution(cube, 1000000, 4.0f, 4096);
  EXPECT_LE(std::size_t(cells[0]) * cells[1] * cells[2], 4096u);
  EXPECT_GE(std::size_t(cells[0]) * cells[1] * cells[2], 1000u);
  cells = choose_resolution(cube, 0, 4.0f, 4096);
  EXPECT_EQ(cells, (std::array<int, 3>{1, 1, 1}));
}

TEST(UniformGrid, EveryCellListsExactlyTheTrianglesThatTouchIt) {
  const TriangleMesh mesh = gen::clustered_triangles(3000, 11);
  BuildOptions options;
  options.grid_lambda = 2.0f;
  const UniformGrid grid = build_uniform_grid(mesh, options);
  ASSERT_EQ(grid.cell_offsets.size(), grid.cell_count() + 1);
  std::size_t checked = 0;
  const int nx = grid.cells_per_axis[0], ny = grid.cells_per_axis[1], nz = grid.cells_per_axis[2];
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const std::size_t cell = std::size_t(x) + std::size_t(nx) * (std::size_t(y) + std::size_t(ny) * std::size_t(z));
        const Vec3f lo = grid.bounds.min + grid.cell_size * Vec3f(float(x), float(y), float(z));
        const Vec3f hi = lo + grid.cell_size;
        std::vector<bool> listed(grid.triangles.size(), false);
        for (std::uint32_t r = grid.cell_offsets[cell]; r < grid.cell_offsets[cell + 1]; ++r) listed[grid.references[r]] = true;
        for (std::size_t i = 0; i < grid.triangles.size(); ++i) {
          const TriangleVertices& t = grid.triangles[i];
          if (overlap_by_clipping(t.v0, t.v1, t.v2, lo, hi)) {
            ++checked;
            // Every truly overlapping triangle is listed (listing a few extra
            // that only touch the enlarged cell is allowed).
            ASSERT_TRUE(listed[i]) << "cell " << cell << " misses triangle " << i;
          }
        }
      }
  EXPECT_GE(grid.references.size(), checked);
  EXPECT_LE(grid.references.size(), checked + checked / 20);
}

TEST(UniformGrid, HugeTrianglesStayWithinTheReferenceBudget) {
  // 200 triangles each spanning the whole scene, plus small ones that make a
  // fine resolution tempting: references must stay bounded.
  TriangleMesh mesh = gen::uniform_triangles(20000, 3);
  for (int i = 0; i < 200; ++i) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    const float z = float(i) / 200.0f;
    mesh.positions.insert(mesh.positions.end(), {{-1, -1, z}, {2, -1, z + 0.01f}, {0.5f, 2, z}});
    mesh.indices.push_back({base, base + 1, base + 2});
  }
  auto accel = test::build(mesh, "grid");
  const AccelStats stats = accel->stats();
  EXPECT_LE(stats.references_per_triangle * double(stats.valid_triangles), double(std::max<std::size_t>(32 * 20200, 1u << 24)));
  const auto hits = test::trace_closest(*accel, {test::make_ray({0.5f, 0.5f, -1}, {0, 0, 1})});
  EXPECT_TRUE(hits[0].is_hit());
}

TEST(UniformGrid, StatsDescribeTheGrid) {
  const TriangleMesh mesh = gen::uniform_triangles(5000, 2);
  auto accel = test::build(mesh, "grid");
  const AccelStats stats = accel->stats();
  EXPECT_EQ(stats.accel, "grid");
  EXPECT_EQ(stats.nodes, std::size_t(stats.cells_per_axis[0]) * stats.cells_per_axis[1] * stats.cells_per_axis[2]);
  EXPECT_NEAR(double(stats.nodes), 4.0 * 5000, 0.35 * 4.0 * 5000);
  EXPECT_GT(stats.empty_cell_fraction, 0.0);
  EXPECT_LT(stats.empty_cell_fraction, 1.0);
  EXPECT_GE(stats.references_per_triangle, 1.0);
  EXPECT_EQ(stats.node_bytes, (stats.nodes + 1) * 4);
}

TEST(UniformGrid, FlatSceneInOnePlane) {
  TriangleMesh mesh;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) test::add_square_z(mesh, float(x), float(y), float(x) + 1, float(y) + 1, 0.0f);
  auto accel = test::build(mesh, "grid");
  EXPECT_EQ(accel->stats().cells_per_axis[2], 1);
  std::vector<Ray> rays;
  for (int i = 0; i < 29; ++i) {
    rays.push_back(test::make_ray({float(i) + 0.3f, 29.5f - float(i), 2}, {0.01f, 0.02f, -1}));
    rays.push_back(test::make_ray({-5, float(i) + 0.5f, 1}, {1, 0, -0.03f}));  // shallow grazing approach
  }
  const auto hits = test::trace_closest(*accel, rays);
  auto reference = test::build(mesh, "naive");
  const auto expected = test::trace_closest(*reference, rays);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_TRUE(hits[i].is_hit());
    EXPECT_EQ(hits[i].t, expected[i].t) << i;
  }
}

}  // namespace
}  // namespace rtaccel::grid
