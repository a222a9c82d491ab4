// The kernel table of one instruction set (wide_kernels.hpp), included at
// the end of each kernel translation unit inside its namespace, after
// wide_kernel.hpp: the same entry points, compiled for that set.
#pragma once
// (no includes: see wide_kernel.hpp)

template <int Width, WideLeaves kLeaves>
WideKernels<Width> kernels() {
  return {&intersect_rays<Width, kLeaves>,          &intersect_rays_counting<Width, kLeaves>,
          &occluded_rays<Width, kLeaves>,           &intersect_rays_filtered<Width, kLeaves>,
          &occluded_rays_filtered<Width, kLeaves>,  &intersect_rays_ordered<Width, kLeaves>,
          &occluded_rays_ordered<Width, kLeaves>};
}
template WideKernels<4> kernels<4, WideLeaves::vertex_packs>();
template WideKernels<8> kernels<8, WideLeaves::vertex_packs>();
template WideKernels<8> kernels<8, WideLeaves::index_packs>();
