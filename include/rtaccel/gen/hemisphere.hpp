// Directions about a surface normal, for the secondary rays of the ray
// generators and the bench's own scenes.
#pragma once

#include <algorithm>
#include <cmath>

#include "rtaccel/geometry.hpp"

namespace rtaccel::gen {

// Orthonormal basis around a unit normal (Duff et al. 2017, "Building an
// orthonormal basis, revisited"); arithmetic only.
inline void orthonormal_basis(Vec3f n, Vec3f& t, Vec3f& b) {
  const float sign = n.z >= 0.0f ? 1.0f : -1.0f;
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = {1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

// Cosine-weighted direction about n by Malley's method: a point uniform in
// the unit disk, from draw_disk_point(x, y), lifted onto the hemisphere.
// Redrawn in the rare case that rounding leaves it not strictly above the
// surface.
template <class DrawDiskPoint>
Vec3f cosine_direction(Vec3f n, DrawDiskPoint&& draw_disk_point) {
  Vec3f t, b;
  orthonormal_basis(n, t, b);
  for (;;) {
    float x = 0, y = 0;
    draw_disk_point(x, y);
    const float z = std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
    const Vec3f d = normalize(t * x + b * y + n * z);
    if (dot(d, n) > 0.0f && is_finite(d)) return d;
  }
}

}  // namespace rtaccel::gen
