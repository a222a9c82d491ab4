// A small, portable random source for the generators.
//
// std::mt19937_64 is specified bit for bit by the standard, but the standard
// distributions (uniform_real_distribution, normal_distribution, ...) are not:
// each standard library may turn the same engine output into different
// numbers. So the generators never use them. Everything here is built from
// the raw 64-bit engine output with integer shifts and IEEE-754 arithmetic
// (+, -, *, /, sqrt are correctly rounded everywhere), and avoids libm
// functions such as log, sin and cos, whose last bit may differ between
// platforms. A scene spec or a ray seed therefore gives the same floats on
// every conforming platform (with floating-point contraction off, which is
// GCC's and Clang's default in ISO C++ mode).
#pragma once

#include <cstdint>
#include <random>

#include "rtaccel/geometry.hpp"

namespace rtaccel::gen {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): decorrelates nearby seeds
// and lets each generator derive its own stream from one user seed.
constexpr std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Random {
 public:
  // `stream` separates the uses of one user seed (scene kind, ray kind).
  explicit Random(std::uint64_t seed, std::uint64_t stream = 0)
      : engine_(mix_seed(seed ^ mix_seed(stream))) {}

  std::uint64_t next_u64() { return engine_(); }

  // Uniform in [0, 1): the top 24 bits, exactly representable as a float.
  float uniform() { return float(engine_() >> 40) * 0x1.0p-24f; }
  // Uniform in [lo, hi).
  float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  // Uniform in [0, 1) with 53 bits.
  double uniform_double() { return double(engine_() >> 11) * 0x1.0p-53; }

  // Uniform integer in [0, n) for n >= 1 (multiply-shift, Lemire 2019,
  // without the rejection step: the bias is below 2^-32 for n < 2^32).
  std::uint32_t below(std::uint32_t n) {
    return std::uint32_t(((engine_() >> 32) * std::uint64_t(n)) >> 32);
  }

  // An approximately standard normal number: the Irwin-Hall sum of 12
  // uniforms minus 6 (mean 0, variance 1, support [-6, 6]). Only additions,
  // so it is bit-for-bit portable, unlike Box-Muller's log and cos; the
  // bounded tails are harmless (welcome, even) for placing clusters.
  double normal() {
    double sum = 0.0;
    for (int i = 0; i < 12; ++i) sum += uniform_double();
    return sum - 6.0;
  }

  // Uniform point in the box [lo, hi].
  Vec3f in_box(Vec3f lo, Vec3f hi) {
    const float x = uniform(lo.x, hi.x);
    const float y = uniform(lo.y, hi.y);
    const float z = uniform(lo.z, hi.z);
    return {x, y, z};
  }

  // Unit vector uniform on the sphere: rejection sampling of the unit ball,
  // then normalisation (only arithmetic and sqrt). The small inner radius
  // keeps the normalisation accurate.
  Vec3f unit_vector() {
    for (;;) {
      const float x = 2.0f * uniform() - 1.0f;
      const float y = 2.0f * uniform() - 1.0f;
      const float z = 2.0f * uniform() - 1.0f;
      const float r2 = x * x + y * y + z * z;
      if (r2 <= 1.0f && r2 >= 1e-4f) {
        const float inv = 1.0f / std::sqrt(r2);
        return {x * inv, y * inv, z * inv};
      }
    }
  }

  // Point uniform in the open unit disk, by rejection.
  void in_disk(float& x, float& y) {
    for (;;) {
      x = 2.0f * uniform() - 1.0f;
      y = 2.0f * uniform() - 1.0f;
      if (x * x + y * y < 1.0f) return;
    }
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace rtaccel::gen
