// A double-precision vector for the rare exact paths of the float tests
// (Moller-Trumbore on tiny triangles, the grid's triangle-box overlap): the
// difference of two floats and the products of such differences are far from
// double's underflow and overflow.
#pragma once

#include <algorithm>
#include <cmath>

#include "rtaccel/geometry.hpp"

namespace rtaccel {

struct Vec3d {
  double x = 0, y = 0, z = 0;
  double operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
};

inline Vec3d to_double(Vec3f v) { return {v.x, v.y, v.z}; }
// p - q, computed in double (exact for floats of similar size).
inline Vec3d difference(Vec3f p, Vec3f q) { return {double(p.x) - q.x, double(p.y) - q.y, double(p.z) - q.z}; }
inline Vec3d difference(const Vec3d& p, const Vec3d& q) { return {p.x - q.x, p.y - q.y, p.z - q.z}; }
inline double dot(const Vec3d& p, const Vec3d& q) { return p.x * q.x + p.y * q.y + p.z * q.z; }
inline Vec3d cross(const Vec3d& p, const Vec3d& q) {
  return {p.y * q.z - p.z * q.y, p.z * q.x - p.x * q.z, p.x * q.y - p.y * q.x};
}
inline double max_abs_component(const Vec3d& v) { return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}); }

}  // namespace rtaccel
