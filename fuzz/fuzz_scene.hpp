// The input language of fuzz_build_trace: bytes -> build options, a small
// mesh and some rays. Every byte string decodes to a scene (bytes past the
// end read as zero), so the fuzzer never wastes an input on a parse error.
//
// Layout (make_seeds.cpp writes seeds in it):
//   u8  options   bit 0: triangle test (0 watertight, 1 Moller-Trumbore)
//                 bits 1-2: grid_max_cells   default, 1, 8, 64
//                 bits 3-4: sah_bins         16, 2, 3, 64
//                 bits 5-6: max_leaf_size / sah_max_leaf_size  4/8, 1/1, 2/2, 16/16
//                 bit 7: max_depth 3 instead of 64
//   u8  encoding  bits 0-1: coordinates  0 lattice, 1 raw float32,
//                           2 lattice * f32 scale, 3 lattice + f32 offset
//                 bits 2-3: grid_lambda  4, 0.25, 32, 1000
//                 bit 4: wide_builder morton instead of sah (bvh4, bvh8)
//   [f32 scale or offset, for coordinate encodings 2 and 3]
//   u8  vertex count (0..255)
//   u16 triangle count (little-endian, taken mod 401)
//   vertices: 3 coordinates each
//   triangles: 3 index bytes each: 0xFF -> 0xFFFFFFFF, 0xFE -> vertex count
//              (just out of range), otherwise byte mod vertex count
//   rays, while input remains (at most 64), each:
//     u8 mode  bits 0-1: 0 free: origin, direction (coordinates)
//                        1 aimed: origin, u8 triangle, u8 a, u8 b: towards
//                          v0 + a (v1 - v0) + b (v2 - v0), a and b in [0, 1]
//                        2 at a vertex: origin, u8 vertex
//                        3 axis-aligned: origin, u8 axis/sign, coordinate
//                          length; the other two components are +0 or -0
//              bits 2-4: tmin  0, 0, 1e-4, -inf, -1, NaN, 0.5, raw f32
//              bits 5-7: tmax  inf, inf, 1, FLT_MAX, 0, NaN, 1e-4, raw f32
//   A lattice coordinate is an int8 s: s * 0.25, except s = -128..-121,
//   which are NaN, +inf, -inf, FLT_MAX, -FLT_MAX, the smallest denormal,
//   1e-30 and 1e30.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/geometry.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::fuzz {

inline constexpr std::size_t kMaxFuzzTriangles = 400;
inline constexpr std::size_t kMaxFuzzRays = 64;

struct FuzzScene {
  BuildOptions options;  // accel is left for the caller to set
  TriangleMesh mesh;
  std::vector<Ray> rays;
};

FuzzScene decode_scene(std::span<const std::uint8_t> bytes);

}  // namespace rtaccel::fuzz
