// A wide BVH as the bytes of a .rtaccel file (docs/file-formats.md), and
// back. Loading checks everything the kernels rely on, so that no file can
// make a query read out of range, loop or overflow its stack.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/bvh/wide_bvh.hpp"

namespace rtaccel::bvh {

// The node width a .rtaccel file holds (4 or 8); throws InvalidStructure for
// anything that is not a .rtaccel header this build reads.
int saved_wide_width(std::span<const std::byte> bytes);

// The checksum a .rtaccel file ends with, of the bytes before it (exposed
// so that tests and the fuzzer can make files whose only fault is elsewhere).
std::uint64_t structure_checksum(std::span<const std::byte> bytes_before_checksum);

template <int Width>
std::vector<std::byte> save_wide(const WideBvh<Width>& bvh, std::size_t mesh_triangles);

struct LoadedWide {
  std::size_t mesh_triangles = 0;
};
template <int Width>
WideBvh<Width> load_wide(std::span<const std::byte> bytes, LoadedWide& facts);

}  // namespace rtaccel::bvh
