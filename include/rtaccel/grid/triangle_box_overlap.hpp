// Exact triangle-box overlap by the separating axis theorem, after
// Akenine-Moller 2001, "Fast 3D triangle-box overlap testing": the triangle
// and the box are disjoint exactly when one of 13 axes separates them (the
// box's 3 face normals, the triangle's normal, and the 9 cross products of
// box edges with triangle edges).
#pragma once

#include <algorithm>
#include <cmath>

#include "rtaccel/geometry.hpp"
#include "rtaccel/vec3d.hpp"

namespace rtaccel::grid {

// True when the closed triangle (a, b, c) and the closed box touch.
// Computed in double: the plane and edge-axis projections are products of
// three coordinates, which overflow float for coordinates beyond about 1e12
// (found by fuzz_build_trace: a triangle spanning 1e14 fell into no cell).
// It runs at build time only.
inline bool triangle_overlaps_box(Vec3f a, Vec3f b, Vec3f c, Vec3f box_center, Vec3f box_half_size) {
  // Work relative to the box centre, so the box is [-h, h].
  const Vec3d v[3] = {difference(a, box_center), difference(b, box_center), difference(c, box_center)};
  const Vec3d h = to_double(box_half_size);

  // Box face normals: the triangle's own bounds against the box.
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = std::min({v[0][axis], v[1][axis], v[2][axis]});
    const double hi = std::max({v[0][axis], v[1][axis], v[2][axis]});
    if (lo > h[axis] || hi < -h[axis]) return false;
  }

  // Edge cross products: axis = e_box x edge. Projecting the box gives a
  // radius; projecting the triangle gives an interval.
  const Vec3d edges[3] = {difference(v[1], v[0]), difference(v[2], v[1]), difference(v[0], v[2])};
  for (const Vec3d& edge : edges) {
    const Vec3d axes[3] = {{0, -edge.z, edge.y}, {edge.z, 0, -edge.x}, {-edge.y, edge.x, 0}};
    for (const Vec3d& axis : axes) {
      const double p0 = dot(axis, v[0]), p1 = dot(axis, v[1]), p2 = dot(axis, v[2]);
      const double radius = h.x * std::abs(axis.x) + h.y * std::abs(axis.y) + h.z * std::abs(axis.z);
      if (std::min({p0, p1, p2}) > radius || std::max({p0, p1, p2}) < -radius) return false;
    }
  }

  // The triangle's plane against the box.
  const Vec3d normal = cross(edges[0], edges[1]);
  const double distance = dot(normal, v[0]);
  const double radius = h.x * std::abs(normal.x) + h.y * std::abs(normal.y) + h.z * std::abs(normal.z);
  return std::abs(distance) <= radius;
}

}  // namespace rtaccel::grid
