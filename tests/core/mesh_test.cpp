#include <gtest/gtest.h>

#include <limits>

#include "rtaccel/mesh.hpp"

namespace rtaccel {
namespace {

TEST(TriangleMesh, ValidateClassifiesEveryKindOfBadTriangle) {
  TriangleMesh mesh;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {nan, 0, 0}, {0, inf, 0}};
  mesh.indices = {
      {0, 1, 2},   // valid
      {0, 1, 3},   // collinear: degenerate
      {0, 0, 2},   // repeated vertex: degenerate
      {0, 1, 4},   // NaN
      {0, 1, 5},   // infinity
      {0, 1, 99},  // out of range
      {2, 1, 0},   // valid (other winding)
  };
  const MeshValidation validation = mesh.validate();
  EXPECT_EQ(validation.triangles, 7u);
  EXPECT_EQ(validation.valid, 2u);
  EXPECT_EQ(validation.degenerate, 2u);
  EXPECT_EQ(validation.non_finite, 2u);
  EXPECT_EQ(validation.index_out_of_range, 1u);
  EXPECT_EQ(validation.flagged(), 5u);
  const std::vector<TriangleFlag> expected = {TriangleFlag::valid,      TriangleFlag::degenerate,
                                              TriangleFlag::degenerate, TriangleFlag::non_finite,
                                              TriangleFlag::non_finite, TriangleFlag::index_out_of_range,
                                              TriangleFlag::valid};
  EXPECT_EQ(validation.flags, expected);
}

TEST(TriangleMesh, BoundsCoverOnlyValidTriangles) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {100, 100, 100}};
  mesh.indices = {{0, 1, 2}, {3, 3, 3}};  // the second is degenerate and far away
  const Aabb box = mesh.bounds();
  EXPECT_EQ(box.min, (Vec3f{0, 0, 0}));
  EXPECT_EQ(box.max, (Vec3f{1, 1, 0}));
}

TEST(TriangleMesh, EmptyMeshHasEmptyBounds) {
  TriangleMesh mesh;
  EXPECT_TRUE(mesh.bounds().is_empty());
  EXPECT_EQ(mesh.validate().valid, 0u);
}

TEST(TriangleMesh, OverflowingNormalIsFlaggedNonFinite) {
  TriangleMesh mesh;
  const float big = 3e38f;
  mesh.positions = {{-big, 0, 0}, {big, 0, 0}, {0, big, 0}};
  mesh.indices = {{0, 1, 2}};
  EXPECT_EQ(mesh.validate().flags[0], TriangleFlag::non_finite);
}

}  // namespace
}  // namespace rtaccel
