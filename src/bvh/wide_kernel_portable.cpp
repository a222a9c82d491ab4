// The wide-BVH kernel for the build's baseline instruction set: SSE2 on
// x86-64 (eight-wide nodes run as two four-wide halves), plain scalar code
// from the vector extensions elsewhere.
#include "wide_kernel_includes.hpp"

#define RTACCEL_KERNEL_AVX2 0

namespace rtaccel::bvh::wide_portable {

#include "wide_kernel.hpp"

#include "wide_kernel_exports.hpp"

}  // namespace rtaccel::bvh::wide_portable
