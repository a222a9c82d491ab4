#include "rtaccel/bvh/wide_bvh.hpp"

#include "rtaccel/accelerator.hpp"
#include "wide_kernels.hpp"

namespace rtaccel::bvh {

const char* to_string(WideIsa isa) {
  switch (isa) {
    case WideIsa::avx512: return "avx512";
    case WideIsa::avx2: return "avx2";
    case WideIsa::portable: break;
  }
  return "portable";
}

bool cpu_has_avx2() {
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
  return wide_avx2::compiled() && __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

bool cpu_has_avx512() {
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
  return wide_avx512::compiled() && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw");
#else
  return false;
#endif
}

WideIsa resolve_wide_isa(const std::string& name) {
  if (name == "auto") {
    if (cpu_has_avx512()) return WideIsa::avx512;
    return cpu_has_avx2() ? WideIsa::avx2 : WideIsa::portable;
  }
  if (name == "portable") return WideIsa::portable;
  if (name == "avx2") {
    if (!cpu_has_avx2()) throw InvalidOptions("wide_isa avx2: this CPU (or build) has no AVX2");
    return WideIsa::avx2;
  }
  if (name == "avx512") {
    if (!cpu_has_avx512()) throw InvalidOptions("wide_isa avx512: this CPU (or build) has no AVX-512 (F, DQ, VL, BW)");
    return WideIsa::avx512;
  }
  throw InvalidOptions("wide_isa must be auto, portable, avx2 or avx512, got '" + name + "'");
}

template <int Width>
Hit WideBvh<Width>::intersect(const Ray& ray, WideIsa isa, TriangleTest test) const {
  Hit hit;
  wide_kernels<Width>(isa, leaves).intersect(*this, test, &ray, &hit, 1);
  return hit;
}

template <int Width>
bool WideBvh<Width>::occluded(const Ray& ray, WideIsa isa, TriangleTest test) const {
  std::uint8_t occluded = 0;
  wide_kernels<Width>(isa, leaves).occluded(*this, test, &ray, &occluded, 1);
  return occluded != 0;
}

template struct WideBvh<4>;
template struct WideBvh<8>;

}  // namespace rtaccel::bvh
