// The wide-BVH kernel compiled for AVX-512 (F, DQ, VL, BW), chosen at run
// time where the CPU has it (resolve_wide_isa): the AVX2 kernel's source,
// which the compiler then gives mask registers for its comparisons and
// selects, and the extra vector registers. Compiled apart from the baseline
// code as the AVX2 kernel is (see wide_kernel_avx2.cpp), without FMA
// (-ffp-contract=off).
#include "wide_kernel_includes.hpp"
#include "../isa_region.hpp"

#if RTACCEL_HAS_ISA_REGIONS

#define RTACCEL_KERNEL_AVX2 1
RTACCEL_BEGIN_AVX512_REGION

namespace rtaccel::bvh::wide_avx512 {

#include "wide_kernel.hpp"

bool compiled() { return true; }
#include "wide_kernel_exports.hpp"

}  // namespace rtaccel::bvh::wide_avx512

RTACCEL_END_ISA_REGION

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
