// The wide-BVH kernel compiled for AVX-512 (F, DQ, VL, BW), chosen at run
// time where the CPU has it (resolve_wide_isa): the AVX2 kernel's source,
// which the compiler then gives mask registers for its comparisons and
// selects, and the extra vector registers. Compiled apart from the baseline
// code as the AVX2 kernel is (see wide_kernel_avx2.cpp), without FMA
// (-ffp-contract=off).
#include "wide_kernel_includes.hpp"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))

#define RTACCEL_KERNEL_AVX2 1
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,avx512f,avx512dq,avx512vl,avx512bw"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,avx512f,avx512dq,avx512vl,avx512bw")
#endif

namespace rtaccel::bvh::wide_avx512 {

#include "wide_kernel.hpp"

bool compiled() { return true; }
#include "wide_kernel_exports.hpp"

}  // namespace rtaccel::bvh::wide_avx512

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#else

namespace rtaccel::bvh::wide_avx512 {
bool compiled() { return false; }
template <int Width, WideLeaves kLeaves>
WideKernels<Width> kernels() {
  return wide_portable::kernels<Width, kLeaves>();
}
template WideKernels<4> kernels<4, WideLeaves::vertex_packs>();
template WideKernels<8> kernels<8, WideLeaves::vertex_packs>();
template WideKernels<8> kernels<8, WideLeaves::index_packs>();
}  // namespace rtaccel::bvh::wide_avx512

#endif
