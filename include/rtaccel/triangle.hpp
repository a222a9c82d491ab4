// Ray-triangle intersection tests over one triangle layout.
//
// Two tests share the layout and the interface, so every structure's
// traversal is a template over the test:
//  - WatertightTest (the default): Woop, Benthin and Wald 2013, "Watertight
//    ray/triangle intersection". No ray passes between two triangles that
//    share an edge, and none through a shared vertex.
//  - MollerTrumboreTest: Moller and Trumbore 1997, "Fast, minimum storage
//    ray-triangle intersection". Slightly cheaper, but a ray through a shared
//    edge can miss both triangles by rounding.
#pragma once

#include <cmath>
#include <cstdint>
#include <utility>

#include "rtaccel/geometry.hpp"

namespace rtaccel {

// The vertices exactly as the mesh holds them (36 bytes). A watertight test
// needs the original coordinates: edges precomputed as v1 - v0 would round
// differently in the two triangles that share them.
struct TriangleVertices {
  Vec3f v0, v1, v2;
};

struct TriangleHit {
  float t, u, v;  // u, v: barycentric weights of v1 and v2
};

// The one answer every structure gives: the closest hit, and among hits at
// exactly the same distance (a ray through an edge two triangles share) the
// lowest triangle index. So the result never depends on a structure's
// traversal order, its build or the thread count. `t` has already passed the
// test against `closest_t` (t <= closest_t).
inline bool is_preferred_hit(float t, std::uint32_t triangle, float closest_t, std::uint32_t closest_triangle) {
  return t < closest_t || triangle < closest_triangle;
}

enum class TriangleTest { watertight, moller_trumbore };
const char* to_string(TriangleTest test);

struct MollerTrumboreTest {
  struct RayData {
    Vec3f org, dir;
    explicit RayData(const Ray& ray) : org(ray.org), dir(ray.dir) {}
  };

  // There is no determinant epsilon: only an exactly parallel ray (det == 0)
  // is rejected, so the test does not depend on the scene's scale. Every
  // comparison is written so that a NaN (from a denormal determinant)
  // rejects the hit instead of accepting it.
  static bool intersect(const TriangleVertices& tri, const RayData& ray, float tmin, float tmax, TriangleHit& hit) {
    const Vec3f edge1 = tri.v1 - tri.v0;
    const Vec3f edge2 = tri.v2 - tri.v0;
    const Vec3f pvec = cross(ray.dir, edge2);
    const float det = dot(edge1, pvec);
    if (det == 0.0f) return false;
    const float inv_det = 1.0f / det;
    const Vec3f tvec = ray.org - tri.v0;
    const float u = dot(tvec, pvec) * inv_det;
    if (!(u >= 0.0f && u <= 1.0f)) return false;
    const Vec3f qvec = cross(tvec, edge1);
    const float v = dot(ray.dir, qvec) * inv_det;
    if (!(v >= 0.0f && u + v <= 1.0f)) return false;
    const float t = dot(edge2, qvec) * inv_det;
    if (!(t >= tmin && t <= tmax)) return false;
    hit = {t, u, v};
    return true;
  }
};

struct WatertightTest {
  // The ray's shear transform, computed once per ray: after it the ray runs
  // along +z from the origin, so the test is 2D edge functions in x and y.
  struct RayData {
    Vec3f org;
    int kx, ky, kz;
    float shear_x, shear_y, scale_z;

    explicit RayData(const Ray& ray) : org(ray.org) {
      const Vec3f d = ray.dir;
      const float ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
      kz = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
      kx = (kz + 1) % 3;
      ky = (kx + 1) % 3;
      // Keep the winding: swapping x and y when looking down -z.
      if (d[kz] < 0.0f) std::swap(kx, ky);
      shear_x = d[kx] / d[kz];
      shear_y = d[ky] / d[kz];
      scale_z = 1.0f / d[kz];
    }
  };

  static bool intersect(const TriangleVertices& tri, const RayData& ray, float tmin, float tmax, TriangleHit& hit) {
    const Vec3f a = tri.v0 - ray.org, b = tri.v1 - ray.org, c = tri.v2 - ray.org;
    const float ax = a[ray.kx] - ray.shear_x * a[ray.kz], ay = a[ray.ky] - ray.shear_y * a[ray.kz];
    const float bx = b[ray.kx] - ray.shear_x * b[ray.kz], by = b[ray.ky] - ray.shear_y * b[ray.kz];
    const float cx = c[ray.kx] - ray.shear_x * c[ray.kz], cy = c[ray.ky] - ray.shear_y * c[ray.kz];
    float u = cx * by - cy * bx;  // weight of v0
    float v = ax * cy - ay * cx;  // weight of v1
    float w = bx * ay - by * ax;  // weight of v2
    // An edge function of exactly zero is decided in double, where the
    // products are exact: the ray then lies on the edge in exact arithmetic
    // too, and both neighbours agree on it (the paper's fallback).
    if (u == 0.0f || v == 0.0f || w == 0.0f) {
      u = float(double(cx) * double(by) - double(cy) * double(bx));
      v = float(double(ax) * double(cy) - double(ay) * double(cx));
      w = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return false;
    const float det = u + v + w;
    if (!(det != 0.0f)) return false;  // parallel to the plane, or NaN
    const float az = ray.scale_z * a[ray.kz], bz = ray.scale_z * b[ray.kz], cz = ray.scale_z * c[ray.kz];
    const float scaled_t = u * az + v * bz + w * cz;
    const float inv_det = 1.0f / det;
    const float t = scaled_t * inv_det;
    if (!(t >= tmin && t <= tmax)) return false;
    hit = {t, v * inv_det, w * inv_det};
    return true;
  }
};

}  // namespace rtaccel
