// Basic geometry: vectors, boxes, rays and hits.
// Ray has exactly the layout of the .rays file record (see
// docs/file-formats.md), so a file body can be viewed as std::span<Ray>; Hit
// is the in-memory answer, which the .hits readers and writers map to their
// version-1 (mesh) or version-2 (scene) records.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>

namespace rtaccel {

struct Vec3f {
  float x = 0, y = 0, z = 0;

  constexpr Vec3f() = default;
  constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3f(float s) : x(s), y(s), z(s) {}

  constexpr float operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  constexpr float& operator[](int axis) { return axis == 0 ? x : (axis == 1 ? y : z); }

  constexpr Vec3f operator+(Vec3f o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3f operator-(Vec3f o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3f operator*(Vec3f o) const { return {x * o.x, y * o.y, z * o.z}; }
  constexpr Vec3f operator*(float s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3f operator/(float s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3f operator-() const { return {-x, -y, -z}; }
  constexpr Vec3f& operator+=(Vec3f o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3f& operator-=(Vec3f o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3f& operator*=(float s) { x *= s; y *= s; z *= s; return *this; }
  constexpr bool operator==(const Vec3f&) const = default;
};

constexpr Vec3f operator*(float s, Vec3f v) { return v * s; }
constexpr float dot(Vec3f a, Vec3f b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3f cross(Vec3f a, Vec3f b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3f v) { return std::sqrt(dot(v, v)); }
inline Vec3f normalize(Vec3f v) { return v / length(v); }
constexpr Vec3f min(Vec3f a, Vec3f b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
constexpr Vec3f max(Vec3f a, Vec3f b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
inline bool is_finite(Vec3f v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline bool has_nan(Vec3f v) { return std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z); }
// The largest |component|: a vector's size in the max norm.
inline float max_abs_component(Vec3f v) { return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}); }

// Axis-aligned box. The default box is empty (min > max) and absorbs any
// point or box it is extended by.
struct Aabb {
  Vec3f min{std::numeric_limits<float>::infinity()};
  Vec3f max{-std::numeric_limits<float>::infinity()};

  static constexpr Aabb empty() { return {}; }
  constexpr bool is_empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
  constexpr void extend(Vec3f p) { min = rtaccel::min(min, p); max = rtaccel::max(max, p); }
  constexpr void extend(const Aabb& b) { min = rtaccel::min(min, b.min); max = rtaccel::max(max, b.max); }
  constexpr Vec3f extent() const { return max - min; }
  constexpr Vec3f center() const { return (min + max) * 0.5f; }
  constexpr int largest_axis() const {
    const Vec3f e = extent();
    return (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
  }
  // Half the surface area: the SAH only ever uses ratios of areas.
  constexpr float half_area() const {
    if (is_empty()) return 0.0f;
    const Vec3f e = extent();
    return e.x * e.y + e.y * e.z + e.z * e.x;
  }
};

// One record of a .rays file: 32 bytes. Directions need not be normalized;
// t is measured in units of dir. A ray reports hits with tmin <= t <= tmax.
struct Ray {
  Vec3f org;
  float tmin = 0.0f;
  Vec3f dir;
  float tmax = std::numeric_limits<float>::infinity();
};

inline constexpr std::uint32_t kInvalidPrim = 0xFFFFFFFFu;
inline constexpr std::uint32_t kInvalidId = 0xFFFFFFFFu;

// A query's answer. prim is the triangle's index in its mesh; u and v are the
// barycentric weights of its second and third vertex. geom and inst name the
// mesh (its geometry id in the scene) and the instance (its user id) that a
// scene query hit; a single-mesh Accelerator leaves them kInvalidId. A miss
// has t = +inf, prim = geom = inst = kInvalidPrim, u = v = 0.
struct Hit {
  float t = std::numeric_limits<float>::infinity();
  std::uint32_t prim = kInvalidPrim;
  float u = 0.0f;
  float v = 0.0f;
  std::uint32_t geom = kInvalidId;
  std::uint32_t inst = kInvalidId;

  constexpr bool is_hit() const { return prim != kInvalidPrim; }
};

static_assert(sizeof(Vec3f) == 12);
static_assert(sizeof(Ray) == 32 && alignof(Ray) == 4);
static_assert(offsetof(Ray, org) == 0 && offsetof(Ray, tmin) == 12);
static_assert(offsetof(Ray, dir) == 16 && offsetof(Ray, tmax) == 28);
// The .hits version-2 record's layout, so a scene's hits can be written as they are.
static_assert(sizeof(Hit) == 24);
static_assert(offsetof(Hit, t) == 0 && offsetof(Hit, prim) == 4);
static_assert(offsetof(Hit, u) == 8 && offsetof(Hit, v) == 12);
static_assert(offsetof(Hit, geom) == 16 && offsetof(Hit, inst) == 20);

// A ray that can never hit anything: a NaN anywhere, an infinite origin or
// direction component (org + t * dir is then infinite or NaN for every t),
// or an empty t-interval.
inline bool is_degenerate_ray(const Ray& ray) {
  // Every query pays for this test, so it is branch-free: x - x is 0 for a
  // finite x and NaN for an infinite or NaN one, so the sum of the six is 0
  // exactly when every component is finite.
  const float finite_sum = ((ray.org.x - ray.org.x) + (ray.org.y - ray.org.y)) + (ray.org.z - ray.org.z) +
                           ((ray.dir.x - ray.dir.x) + (ray.dir.y - ray.dir.y)) + (ray.dir.z - ray.dir.z);
  return !(finite_sum == 0.0f) | !(ray.tmin <= ray.tmax);  // NaN in tmin or tmax fails the comparison
}

// The ray every structure actually traces, so that all of them (naive
// included) answer the same query. Directions the float tests cannot handle
// are rewritten once per ray; an ordinary ray passes through unchanged:
// - A direction component below FLT_MIN in magnitude (a denormal) becomes
//   zero: its reciprocal, which the slab test needs, overflows, so no box
//   distance along that axis would be right.
// - A direction whose largest component lies outside [2^-32, 2^32] is
//   scaled by a power of two s into [1, 2); distances scale by 1/s, exactly,
//   and a hit distance is mapped back with to_caller_t. Without it, 1/dir of
//   a huge direction is denormal and loses the precision the slab test
//   needs, and the triangle test's 1/dir of a tiny one overflows its
//   products (a false hit at t = -0 for a ray leaving the plane). A tiny
//   direction is left alone when scaling would push a non-zero, finite tmin
//   or tmax into underflow, which would change which hits lie in the interval.
// - tmin and tmax are clamped to [-FLT_MAX, FLT_MAX]: a hit distance that
//   overflowed to infinity is no hit.
struct TraceableRay {
  Ray ray;
  float t_scale = 1.0f;  // caller's t = traced t * t_scale

  [[gnu::always_inline]] explicit TraceableRay(const Ray& input) : ray(input) {
    ray.tmax = std::min(ray.tmax, std::numeric_limits<float>::max());  // NaN stays NaN
    ray.tmin = std::max(ray.tmin, -std::numeric_limits<float>::max());
    // The common case, checked inline because every query pays for it: no
    // denormal component and a largest one in range (NaN fails the test).
    constexpr float kMinNormal = std::numeric_limits<float>::min();
    const float ax = std::fabs(ray.dir.x), ay = std::fabs(ray.dir.y), az = std::fabs(ray.dir.z);
    const bool no_denormal = (ax >= kMinNormal || ax == 0.0f) && (ay >= kMinNormal || ay == 0.0f) &&
                             (az >= kMinNormal || az == 0.0f);
    const float largest_component = std::max(ax, std::max(ay, az));
    if (!(no_denormal && largest_component >= 0x1p-32f && largest_component <= 0x1p32f)) rewrite_direction();
  }

 private:
  // Out of line: only unusual directions get here.
  [[gnu::noinline]] void rewrite_direction() {
    constexpr float kMinNormal = std::numeric_limits<float>::min();
    Vec3f& dir = ray.dir;
    float largest = 0.0f;
    for (float* component : {&dir.x, &dir.y, &dir.z}) {
      if (std::fabs(*component) < kMinNormal) *component = std::copysign(0.0f, *component);
      largest = std::max(largest, std::fabs(*component));
    }
    const bool huge = largest > 0x1p32f, tiny = largest > 0.0f && largest < 0x1p-32f;
    if (!(huge || tiny) || !std::isfinite(largest)) return;
    int exponent = 0;
    std::frexp(largest, &exponent);  // largest = m * 2^exponent, m in [0.5, 1)
    const float to_unit = std::ldexp(1.0f, 1 - exponent);
    const auto survives = [&](float t) {
      return t == 0.0f || std::isinf(t) || std::fabs(t / to_unit) >= kMinNormal;
    };
    if (tiny && !(survives(ray.tmin) && survives(ray.tmax))) return;
    t_scale = to_unit;
    dir = Vec3f(dir.x * to_unit, dir.y * to_unit, dir.z * to_unit);
    for (float* component : {&dir.x, &dir.y, &dir.z})
      if (std::fabs(*component) < kMinNormal) *component = std::copysign(0.0f, *component);
    ray.tmin = std::max(ray.tmin / to_unit, -std::numeric_limits<float>::max());
    ray.tmax = std::min(ray.tmax / to_unit, std::numeric_limits<float>::max());
  }

 public:
  float to_caller_t(float t) const { return t * t_scale; }
};

}  // namespace rtaccel
