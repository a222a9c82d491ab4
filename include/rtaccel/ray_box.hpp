// Ray-box slab test (Kay and Kajiya 1986) in the robust form of Ize 2013,
// "Robust BVH ray traversal".
#pragma once

#include <limits>

#include "rtaccel/geometry.hpp"

namespace rtaccel {

// The per-ray values the slab test reuses for every box.
struct BoxTestRay {
  Vec3f org;
  Vec3f inv_dir;  // 1/dir: a zero component gives +-infinity, which is intended
  bool dir_negative[3];

  explicit BoxTestRay(const Ray& ray)
      : org(ray.org),
        inv_dir(1.0f / ray.dir.x, 1.0f / ray.dir.y, 1.0f / ray.dir.z),
        dir_negative{std::signbit(ray.dir.x), std::signbit(ray.dir.y), std::signbit(ray.dir.z)} {}
};

// Ize 2013: scaling the far distance by 1 + 2*gamma(3), with
// gamma(n) = n*eps / (1 - n*eps) and eps = 2^-24, makes the float slab test
// conservative: no box that the exact ray crosses is missed through rounding.
inline constexpr float kRobustFarScale = 1.0f + 2.0f * (3.0f * 0x1p-24f / (1.0f - 3.0f * 0x1p-24f));

// Accumulate a slab distance into the running entry/exit distance. A NaN
// candidate arises only as 0 * inf, when the origin lies exactly on a slab
// plane of an axis the ray is parallel to; the ray then lies within that slab,
// so the candidate must not restrict the interval: it is ignored.
inline float entry_max(float entry, float candidate) { return candidate > entry ? candidate : entry; }
inline float exit_min(float exit, float candidate) { return candidate < exit ? candidate : exit; }

// True when the ray's interval [tmin, tmax] overlaps the closed box; `entry`
// receives the distance where the ray enters it (tmin if it starts inside).
inline bool intersect_box(Vec3f box_min, Vec3f box_max, const BoxTestRay& ray, float tmin, float tmax,
                          float& entry) {
  float t_entry = tmin;
  float t_exit = tmax;
  for (int axis = 0; axis < 3; ++axis) {
    const float near_plane = ray.dir_negative[axis] ? box_max[axis] : box_min[axis];
    const float far_plane = ray.dir_negative[axis] ? box_min[axis] : box_max[axis];
    const float t_near = (near_plane - ray.org[axis]) * ray.inv_dir[axis];
    const float t_far = (far_plane - ray.org[axis]) * ray.inv_dir[axis] * kRobustFarScale;
    t_entry = entry_max(t_entry, t_near);
    t_exit = exit_min(t_exit, t_far);
  }
  entry = t_entry;
  return t_entry <= t_exit;
}

}  // namespace rtaccel
