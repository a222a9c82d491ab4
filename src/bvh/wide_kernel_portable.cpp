// The wide-BVH kernel for the build's baseline instruction set: SSE2 on
// x86-64 (eight-wide nodes run as two four-wide halves), plain scalar code
// from the vector extensions elsewhere.
#include "wide_kernel_includes.hpp"

#define RTACCEL_KERNEL_AVX2 0

namespace rtaccel::bvh::wide_portable {

#include "wide_kernel.hpp"

template <int Width>
WideKernels<Width> kernels() {
  return {&intersect_rays<Width>,          &intersect_rays_counting<Width>, &occluded_rays<Width>,
          &intersect_rays_filtered<Width>, &occluded_rays_filtered<Width>,  &intersect_rays_ordered<Width>,
          &occluded_rays_ordered<Width>};
}
template WideKernels<4> kernels<4>();
template WideKernels<8> kernels<8>();

}  // namespace rtaccel::bvh::wide_portable
