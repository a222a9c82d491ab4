// Ray-triangle intersection on a precomputed layout.
#pragma once

#include <cstdint>

#include "rtaccel/geometry.hpp"

namespace rtaccel {

// What the intersection test reads: a vertex and the two edges leaving it.
// 36 bytes; the structures store these in their own traversal order.
struct PrecomputedTriangle {
  Vec3f v0;
  Vec3f edge1;  // v1 - v0
  Vec3f edge2;  // v2 - v0

  static PrecomputedTriangle from_vertices(Vec3f a, Vec3f b, Vec3f c) { return {a, b - a, c - a}; }
};

struct TriangleHit {
  float t, u, v;
};

// Moller and Trumbore 1997, "Fast, minimum storage ray-triangle intersection".
// Reports a hit with tmin <= t <= tmax. There is no determinant epsilon: only
// an exactly parallel ray (det == 0) is rejected, so the test does not depend
// on the scene's scale. Every comparison is written so that a NaN (from a
// denormal determinant) rejects the hit instead of accepting it.
inline bool intersect_triangle(const PrecomputedTriangle& tri, Vec3f org, Vec3f dir, float tmin, float tmax,
                               TriangleHit& hit) {
  const Vec3f pvec = cross(dir, tri.edge2);
  const float det = dot(tri.edge1, pvec);
  if (det == 0.0f) return false;
  const float inv_det = 1.0f / det;
  const Vec3f tvec = org - tri.v0;
  const float u = dot(tvec, pvec) * inv_det;
  if (!(u >= 0.0f && u <= 1.0f)) return false;
  const Vec3f qvec = cross(tvec, tri.edge1);
  const float v = dot(dir, qvec) * inv_det;
  if (!(v >= 0.0f && u + v <= 1.0f)) return false;
  const float t = dot(tri.edge2, qvec) * inv_det;
  if (!(t >= tmin && t <= tmax)) return false;
  hit = {t, u, v};
  return true;
}

}  // namespace rtaccel
