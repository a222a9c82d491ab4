// The wide-BVH kernels each instruction set exports: batch loops over a
// range of rays, so that a batch crosses into the chosen kernel once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"

namespace rtaccel::bvh {

template <int Width>
struct WideKernels {
  void (*intersect)(const WideBvh<Width>&, TriangleTest, const Ray*, Hit*, std::size_t);
  void (*intersect_counting)(const WideBvh<Width>&, TriangleTest, const Ray*, Hit*, RayCost*, std::size_t);
  void (*occluded)(const WideBvh<Width>&, TriangleTest, const Ray*, std::uint8_t*, std::size_t);
  void (*intersect_filtered)(const WideBvh<Width>&, TriangleTest, const Ray*, Hit*, std::size_t, const HitFilter&);
  void (*occluded_filtered)(const WideBvh<Width>&, TriangleTest, const Ray*, std::uint8_t*, std::size_t,
                            const HitFilter&);
  // rays[order[i]] for i < count (order null: rays[i]), in that order
  // (ray_order.hpp), coherent runs as ray streams: hits[order[i]], occluded[order[i]].
  void (*intersect_ordered)(const WideBvh<Width>&, TriangleTest, const Ray*, const std::uint32_t* order, std::size_t,
                            Hit*);
  void (*occluded_ordered)(const WideBvh<Width>&, TriangleTest, const Ray*, const std::uint32_t* order, std::size_t,
                           std::uint8_t*);
};

// Each instruction set's table, for either leaf layout (index_packs: bvh8
// only).
namespace wide_portable {
template <int Width, WideLeaves kLeaves>
WideKernels<Width> kernels();
}
namespace wide_avx2 {
// False where the build has no AVX2 kernel (not x86-64, or a compiler
// without the target attribute).
bool compiled();
template <int Width, WideLeaves kLeaves>
WideKernels<Width> kernels();
}  // namespace wide_avx2

namespace wide_avx512 {
bool compiled();
template <int Width, WideLeaves kLeaves>
WideKernels<Width> kernels();
}  // namespace wide_avx512

template <int Width, WideLeaves kLeaves = WideLeaves::vertex_packs>
WideKernels<Width> wide_kernels(WideIsa isa) {
  static_assert(Width == 8 || kLeaves == WideLeaves::vertex_packs, "compact leaves: bvh8 only");
  switch (isa) {
    case WideIsa::avx512: return wide_avx512::kernels<Width, kLeaves>();
    case WideIsa::avx2: return wide_avx2::kernels<Width, kLeaves>();
    case WideIsa::portable: break;
  }
  return wide_portable::kernels<Width, kLeaves>();
}

// The table for a tree's own layout.
template <int Width>
WideKernels<Width> wide_kernels(WideIsa isa, WideLeaves leaves) {
  if constexpr (Width == 8) {
    if (leaves == WideLeaves::index_packs) return wide_kernels<8, WideLeaves::index_packs>(isa);
  } else if (leaves == WideLeaves::index_packs) {
    throw std::logic_error("compact leaves: bvh8 only");
  }
  return wide_kernels<Width>(isa);
}

}  // namespace rtaccel::bvh
