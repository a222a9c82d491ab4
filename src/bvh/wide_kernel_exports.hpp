// The kernel table of one instruction set (wide_kernels.hpp), included at
// the end of each kernel translation unit inside its namespace, after
// wide_kernel.hpp: the same entry points, compiled for that set.
#pragma once
// (no includes: see wide_kernel.hpp)

template <int Width>
WideKernels<Width> kernels() {
  return {&intersect_rays<Width>,          &intersect_rays_counting<Width>, &occluded_rays<Width>,
          &intersect_rays_filtered<Width>, &occluded_rays_filtered<Width>,  &intersect_rays_ordered<Width>,
          &occluded_rays_ordered<Width>};
}
template WideKernels<4> kernels<4>();
template WideKernels<8> kernels<8>();
