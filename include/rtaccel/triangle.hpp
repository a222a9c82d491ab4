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

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "rtaccel/geometry.hpp"
#include "rtaccel/vec3d.hpp"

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
    float dir_size;  // largest |dir| component
    explicit RayData(const Ray& ray)
        : org(ray.org), dir(ray.dir), dir_size(max_abs_component(ray.dir)) {}
  };

  // The determinant test is relative, so the test does not depend on the
  // scene's scale: a ray within about 2^-20 radians of the triangle's plane
  // is treated as parallel. There det is mostly rounding error, and 1/det
  // scatters u, v and t anywhere along the ray (fuzz_build_trace found a
  // "hit" at the ray origin, 16 units from a triangle whose edge the ray ran
  // along). Every comparison is written so that a NaN rejects the hit instead
  // of accepting it, and a determinant without a usable reciprocal (denormal,
  // or overflowed for coordinates near FLT_MAX) rejects it too.
  // kCountOnce: a zero weight (a ray through an edge or a corner) counts
  // only on the triangle that owns that edge by a fill rule, so that each
  // crossing of a surface is reported once (rtaccel/all_hits.hpp); off, a
  // ray through a shared edge hits both triangles, as a closest-hit query
  // wants (it keeps the lower index).
  template <bool kCountOnce = false>
  static bool intersect(const TriangleVertices& tri, const RayData& ray, float tmin, float tmax, TriangleHit& hit) {
    const Vec3f edge1 = tri.v1 - tri.v0;
    const Vec3f edge2 = tri.v2 - tri.v0;
    const Vec3f pvec = cross(ray.dir, edge2);
    const float det = dot(edge1, pvec);
    const float det_size = ray.dir_size * max_abs_component(edge1) * max_abs_component(edge2);
    if (!(det_size >= kSmallestInFloat)) return intersect_in_double(tri, ray, tmin, tmax, hit);
    if (!(std::fabs(det) > det_size * kParallelBelow)) return false;
    const float inv_det = 1.0f / det;
    if (!(std::fabs(inv_det) < std::numeric_limits<float>::infinity() && inv_det != 0.0f)) return false;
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

 private:
  static constexpr float kParallelBelow = 0x1p-20f;
  // Below this, the determinant's triple products underflow in float (edges
  // near 1e-19: fuzz_build_trace found a false hit at t = -0); such
  // triangles are tested in double, where those products stay normal.
  static constexpr float kSmallestInFloat = 0x1p-90f;

  static bool intersect_in_double(const TriangleVertices& tri, const RayData& ray, float tmin, float tmax,
                                  TriangleHit& hit) {
    const Vec3d edge1 = difference(tri.v1, tri.v0), edge2 = difference(tri.v2, tri.v0);
    const Vec3d dir = to_double(ray.dir);
    const Vec3d pvec = cross(dir, edge2);
    const double det = dot(edge1, pvec);
    const double det_size = double(ray.dir_size) * max_abs_component(edge1) * max_abs_component(edge2);
    if (!(std::fabs(det) > det_size * double(kParallelBelow))) return false;
    const Vec3d tvec = difference(ray.org, tri.v0);
    const double u = dot(tvec, pvec) / det;
    if (!(u >= 0.0 && u <= 1.0)) return false;
    const Vec3d qvec = cross(tvec, edge1);
    const double v = dot(dir, qvec) / det;
    if (!(v >= 0.0 && u + v <= 1.0)) return false;
    const float t = float(dot(edge2, qvec) / det);
    if (!(t >= tmin && t <= tmax)) return false;
    hit = {t, float(u), float(v)};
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

    RayData() = default;  // uninitialized: for kernels that prepare it lazily
    [[gnu::always_inline]] explicit RayData(const Ray& ray) : org(ray.org) {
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

  // kCountOnce: a zero weight (a ray through an edge or a corner) counts
  // only on the triangle that owns that edge by a fill rule, so that each
  // crossing of a surface is reported once (rtaccel/all_hits.hpp); off, a
  // ray through a shared edge hits both triangles, as a closest-hit query
  // wants (it keeps the lower index).
  template <bool kCountOnce = false>
  static bool intersect(const TriangleVertices& tri, const RayData& ray, float tmin, float tmax, TriangleHit& hit) {
    const Vec3f a = tri.v0 - ray.org, b = tri.v1 - ray.org, c = tri.v2 - ray.org;
    const float ax = a[ray.kx] - ray.shear_x * a[ray.kz], ay = a[ray.ky] - ray.shear_y * a[ray.kz];
    const float bx = b[ray.kx] - ray.shear_x * b[ray.kz], by = b[ray.ky] - ray.shear_y * b[ray.kz];
    const float cx = c[ray.kx] - ray.shear_x * c[ray.kz], cy = c[ray.ky] - ray.shear_y * c[ray.kz];
    const float u = cx * by - cy * bx;  // weight of v0
    const float v = ax * cy - ay * cx;  // weight of v1
    const float w = bx * ay - by * ax;  // weight of v2
    if (needs_exact(u) || needs_exact(v) || needs_exact(w))
      return intersect_near_edge<kCountOnce>(a, b, c, ax, ay, bx, by, cx, cy, u, v, w, ray, tmin, tmax, hit);
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return false;
    const float det = u + v + w;  // weights of one sign, each in [2^-100, 2^100]: no overflow, no zero
    const float az = ray.scale_z * a[ray.kz], bz = ray.scale_z * b[ray.kz], cz = ray.scale_z * c[ray.kz];
    const float scaled_t = u * az + v * bz + w * cz;
    const float inv_det = 1.0f / det;
    const float t = scaled_t * inv_det;
    if (!(t >= tmin && t <= tmax)) return false;
    hit = {t, v * inv_det, w * inv_det};
    return true;
  }

 private:
  // An edge function this small is recomputed in double, where the products
  // of two floats are exact. At exactly zero this is the paper's fallback:
  // the ray lies on the edge in exact arithmetic too, and both triangles that
  // share the edge decide it alike. Just above zero, the float products have
  // underflowed into denormals (coordinates below about 2^-63 relative to
  // the ray origin) and neither the sign nor t can be trusted in float (found
  // by fuzz_build_trace on triangles of size 1e-20). An edge shared by two
  // triangles has the same float value in both, so both take the same path.
  // Above 2^100 (coordinates beyond about 2^50 from the origin) the float
  // products overflow towards infinity, and the same applies.
  static constexpr float kExactBelow = 0x1p-100f;
  static constexpr float kExactAbove = 0x1p100f;
  static bool needs_exact(float weight) {
    const float magnitude = std::fabs(weight);
    return !(magnitude >= kExactBelow && magnitude <= kExactAbove);  // NaN too
  }

  // The fill rule for a zero edge function on the edge from p to q (sheared
  // 2D coordinates) of a triangle whose determinant has the sign of
  // `facing`: the edge, taken in the direction that keeps the triangle on
  // one fixed side, points up (+y), or left (-x) when horizontal. The
  // neighbour across the edge has the same edge function negated, bit for
  // bit, and takes the edge the other way: exactly one of the two owns it;
  // around a shared corner exactly one triangle of the fan does.
  static bool owns_edge(float px, float py, float qx, float qy, double facing) {
    const bool up = facing > 0 ? qy > py : qy < py;
    const bool horizontal_left = qy == py && (facing > 0 ? qx < px : qx > px);
    return up || horizontal_left;
  }

  template <bool kCountOnce>
  static bool intersect_near_edge(const Vec3f& a, const Vec3f& b, const Vec3f& c, float ax, float ay, float bx,
                                  float by, float cx, float cy, float u_float, float v_float, float w_float,
                                  const RayData& ray, float tmin, float tmax, TriangleHit& hit) {
    const double u = needs_exact(u_float) ? double(cx) * double(by) - double(cy) * double(bx) : u_float;
    const double v = needs_exact(v_float) ? double(ax) * double(cy) - double(ay) * double(cx) : v_float;
    const double w = needs_exact(w_float) ? double(bx) * double(ay) - double(by) * double(ax) : w_float;
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return false;
    const double det = u + v + w;
    if (!(det != 0.0)) return false;  // parallel to the plane, or NaN
    if constexpr (kCountOnce) {
      if (u == 0.0 && !owns_edge(bx, by, cx, cy, det)) return false;  // u: the edge b -> c
      if (v == 0.0 && !owns_edge(cx, cy, ax, ay, det)) return false;  // v: c -> a
      if (w == 0.0 && !owns_edge(ax, ay, bx, by, det)) return false;  // w: a -> b
    }
    const double scale_z = ray.scale_z;
    const double scaled_t = u * (scale_z * a[ray.kz]) + v * (scale_z * b[ray.kz]) + w * (scale_z * c[ray.kz]);
    const float t = float(scaled_t / det);
    if (!(t >= tmin && t <= tmax)) return false;
    hit = {t, float(v / det), float(w / det)};
    return true;
  }
};

}  // namespace rtaccel
