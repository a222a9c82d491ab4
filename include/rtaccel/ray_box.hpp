// Ray-box slab test (Kay and Kajiya 1986) in the robust form of Ize 2013,
// "Robust BVH ray traversal".
#pragma once

#include <cmath>
#include <limits>

#include "rtaccel/geometry.hpp"

namespace rtaccel {

// The per-ray values the slab test reuses for every box. The near and far
// planes of each axis are chosen once per ray from the direction's sign (the
// ray's octant), so the per-box test has no branches and no min/max pairs.
struct BoxTestRay {
  Vec3f org;
  Vec3f inv_dir;  // 1/dir: a zero component gives +-infinity, which is intended
  // Offsets into a box stored as {min.x, min.y, min.z, max.x, max.y, max.z}.
  int near_x, near_y, near_z, far_x, far_y, far_z;

  [[gnu::always_inline]] explicit BoxTestRay(const Ray& ray)
      : org(ray.org),
        inv_dir(1.0f / ray.dir.x, 1.0f / ray.dir.y, 1.0f / ray.dir.z),
        near_x(std::signbit(ray.dir.x) ? 3 : 0),
        near_y(std::signbit(ray.dir.y) ? 4 : 1),
        near_z(std::signbit(ray.dir.z) ? 5 : 2),
        far_x(near_x ^ 3),
        far_y(1 + ((near_y - 1) ^ 3)),
        far_z(2 + ((near_z - 2) ^ 3)) {}
};

// Ize 2013: enlarging the far distance by 2*gamma(3) of its magnitude, with
// gamma(n) = n*eps / (1 - n*eps) and eps = 2^-24, makes the float slab test
// conservative: no box that the exact ray crosses is missed through rounding.
// The paper multiplies by 1 + 2*gamma(3), which assumes a far distance >= 0;
// with tmin < 0 a box behind the origin has a negative one, which that product
// would shrink (found by fuzz_build_trace), so the margin uses |far|.
inline constexpr float kRobustFarMargin = 2.0f * (3.0f * 0x1p-24f / (1.0f - 3.0f * 0x1p-24f));

// Accumulate a slab distance into the running entry/exit distance. A NaN
// candidate arises only as 0 * inf, when the origin lies exactly on a slab
// plane of an axis the ray is parallel to; the ray then lies within that slab,
// so the candidate must not restrict the interval: it is ignored.
inline float entry_max(float entry, float candidate) { return candidate > entry ? candidate : entry; }
inline float exit_min(float exit, float candidate) { return candidate < exit ? candidate : exit; }

// True when the ray's interval [tmin, tmax] overlaps the closed box
// `bounds` = {min.x, min.y, min.z, max.x, max.y, max.z}; `entry` receives the
// distance where the ray enters it (tmin if it starts inside).
inline bool intersect_box(const float* bounds, const BoxTestRay& ray, float tmin, float tmax, float& entry) {
  const float near_x = (bounds[ray.near_x] - ray.org.x) * ray.inv_dir.x;
  const float near_y = (bounds[ray.near_y] - ray.org.y) * ray.inv_dir.y;
  const float near_z = (bounds[ray.near_z] - ray.org.z) * ray.inv_dir.z;
  const float far_x = (bounds[ray.far_x] - ray.org.x) * ray.inv_dir.x;
  const float far_y = (bounds[ray.far_y] - ray.org.y) * ray.inv_dir.y;
  const float far_z = (bounds[ray.far_z] - ray.org.z) * ray.inv_dir.z;
  const float t_entry = entry_max(entry_max(entry_max(tmin, near_x), near_y), near_z);
  // Widening the smallest far distance widens each of them: x + |x| * m is
  // increasing. An exit of -inf (a slab the ray never reaches) gives NaN: a miss.
  const float t_exit = exit_min(exit_min(exit_min(tmax, far_x), far_y), far_z);
  entry = t_entry;
  return t_entry <= t_exit + std::fabs(t_exit) * kRobustFarMargin;
}

inline bool intersect_box(Vec3f box_min, Vec3f box_max, const BoxTestRay& ray, float tmin, float tmax, float& entry) {
  const float bounds[6] = {box_min.x, box_min.y, box_min.z, box_max.x, box_max.y, box_max.z};
  return intersect_box(bounds, ray, tmin, tmax, entry);
}

}  // namespace rtaccel
