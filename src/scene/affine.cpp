#include "rtaccel/affine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rtaccel::affine {

namespace {

double determinant(const Transform3x4& t) {
  const auto& m = t.m;
  return double(m[0]) * (double(m[5]) * m[10] - double(m[6]) * m[9]) -
         double(m[1]) * (double(m[4]) * m[10] - double(m[6]) * m[8]) +
         double(m[2]) * (double(m[4]) * m[9] - double(m[5]) * m[8]);
}

}  // namespace

std::optional<std::string> transform_problem(const Transform3x4& object_to_world) {
  for (const float element : object_to_world.m)
    if (!std::isfinite(element)) return "has a NaN or infinite element";
  // Singular relative to the matrix's own scale: a uniform scale by s has
  // det = s^3 and passes at any s; a matrix that flattens space does not.
  double largest = 0;
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 3; ++column)
      largest = std::max(largest, std::fabs(double(object_to_world.m[row * 4 + column])));
  const double det = determinant(object_to_world);
  if (!(largest > 0) || !(std::fabs(det) > 1e-12 * largest * largest * largest)) return "is singular";
  const Transform3x4 inverted = inverse(object_to_world);
  for (const float element : inverted.m)
    if (!std::isfinite(element)) return "has an inverse outside the float range";
  return std::nullopt;
}

Transform3x4 inverse(const Transform3x4& object_to_world) {
  const auto& m = object_to_world.m;
  const double det = determinant(object_to_world);
  double a[3][3];
  // The adjugate over the determinant.
  a[0][0] = (double(m[5]) * m[10] - double(m[6]) * m[9]) / det;
  a[0][1] = (double(m[2]) * m[9] - double(m[1]) * m[10]) / det;
  a[0][2] = (double(m[1]) * m[6] - double(m[2]) * m[5]) / det;
  a[1][0] = (double(m[6]) * m[8] - double(m[4]) * m[10]) / det;
  a[1][1] = (double(m[0]) * m[10] - double(m[2]) * m[8]) / det;
  a[1][2] = (double(m[2]) * m[4] - double(m[0]) * m[6]) / det;
  a[2][0] = (double(m[4]) * m[9] - double(m[5]) * m[8]) / det;
  a[2][1] = (double(m[1]) * m[8] - double(m[0]) * m[9]) / det;
  a[2][2] = (double(m[0]) * m[5] - double(m[1]) * m[4]) / det;
  const double translation[3] = {m[3], m[7], m[11]};
  Transform3x4 result;
  for (int row = 0; row < 3; ++row) {
    double moved = 0;
    for (int column = 0; column < 3; ++column) {
      result.m[row * 4 + column] = static_cast<float>(a[row][column]);
      moved += a[row][column] * translation[column];
    }
    result.m[row * 4 + 3] = static_cast<float>(-moved);
  }
  return result;
}

Aabb world_bounds(const Transform3x4& object_to_world, const Aabb& object_bounds) {
  if (object_bounds.is_empty()) return {};
  const auto& m = object_to_world.m;
  double low[3] = {INFINITY, INFINITY, INFINITY}, high[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int corner = 0; corner < 8; ++corner) {
    const double p[3] = {(corner & 1) ? object_bounds.max.x : object_bounds.min.x,
                         (corner & 2) ? object_bounds.max.y : object_bounds.min.y,
                         (corner & 4) ? object_bounds.max.z : object_bounds.min.z};
    for (int row = 0; row < 3; ++row) {
      const double w = m[row * 4] * p[0] + m[row * 4 + 1] * p[1] + m[row * 4 + 2] * p[2] + m[row * 4 + 3];
      low[row] = std::min(low[row], w);
      high[row] = std::max(high[row], w);
    }
  }
  // A ray's float transform into object space errs by a few ulps of the
  // coordinates involved; 2^-18 of the box's size and position covers it.
  double size = 0;
  for (int axis = 0; axis < 3; ++axis)
    size = std::max({size, high[axis] - low[axis], std::fabs(low[axis]), std::fabs(high[axis])});
  const double pad = size * 0x1p-18;
  Aabb world;
  constexpr double kMax = std::numeric_limits<float>::max();
  for (int axis = 0; axis < 3; ++axis) {
    world.min[axis] = static_cast<float>(std::max(low[axis] - pad, -kMax));
    world.max[axis] = static_cast<float>(std::min(high[axis] + pad, kMax));
  }
  return world;
}

}  // namespace rtaccel::affine
