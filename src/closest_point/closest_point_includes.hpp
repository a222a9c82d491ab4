// What closest_point_walk.hpp uses, included (and so compiled for the
// baseline) before a translation unit opens its instruction-set namespace;
// and the two instruction sets' entry points.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <type_traits>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/closest_point.hpp"

namespace rtaccel::closest_point {

inline constexpr int kWidth = 8;

// The answer for a NaN or infinite point, or a mesh without valid triangles.
inline ClosestPoint no_point() {
  ClosestPoint none;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  none.point = {nan, nan, nan};
  none.distance = std::numeric_limits<float>::infinity();
  return none;
}

}  // namespace rtaccel::closest_point

// Each instruction set's entry points (closest_point_walk.hpp);
// avx2::compiled() is false where the compiler cannot target AVX2.
namespace rtaccel::closest_point::portable {
void answer_in_order(const bvh::WideBvh<kWidth>& tree, std::span<const Vec3f> points,
                     std::span<const std::uint64_t> order, std::size_t begin, std::size_t end,
                     std::span<ClosestPoint> out);
ClosestPoint answer_one(const bvh::WideBvh<kWidth>& tree, Vec3f point);
}  // namespace rtaccel::closest_point::portable
namespace rtaccel::closest_point::avx2 {
void answer_in_order(const bvh::WideBvh<kWidth>& tree, std::span<const Vec3f> points,
                     std::span<const std::uint64_t> order, std::size_t begin, std::size_t end,
                     std::span<ClosestPoint> out);
ClosestPoint answer_one(const bvh::WideBvh<kWidth>& tree, Vec3f point);
bool compiled();
}  // namespace rtaccel::closest_point::avx2
