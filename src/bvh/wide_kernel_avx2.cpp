// The wide-BVH kernel compiled for AVX2, chosen at run time where the CPU
// has it (resolve_wide_isa). Only this file's functions are compiled for
// AVX2: the headers are included first, for the baseline, and the kernel
// lives in its own namespace, so no inline function the baseline code may
// call is ever replaced by an AVX2 copy. AVX2 without FMA: the answers must
// match the scalar code's to the bit.
#include "wide_kernel_includes.hpp"
#include "../isa_region.hpp"

#if RTACCEL_HAS_ISA_REGIONS

#define RTACCEL_KERNEL_AVX2 1
RTACCEL_BEGIN_AVX2_REGION

namespace rtaccel::bvh::wide_avx2 {

#include "wide_kernel.hpp"

bool compiled() { return true; }
#include "wide_kernel_exports.hpp"

}  // namespace rtaccel::bvh::wide_avx2

RTACCEL_END_ISA_REGION

#else

namespace rtaccel::bvh::wide_avx2 {
bool compiled() { return false; }
template <int Width, WideLeaves kLeaves>
WideKernels<Width> kernels() {
  return wide_portable::kernels<Width, kLeaves>();
}
template WideKernels<4> kernels<4, WideLeaves::vertex_packs>();
template WideKernels<8> kernels<8, WideLeaves::vertex_packs>();
template WideKernels<8> kernels<8, WideLeaves::index_packs>();
}  // namespace rtaccel::bvh::wide_avx2

#endif
