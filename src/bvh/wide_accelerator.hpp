#pragma once

#include <cstddef>
#include <memory>
#include <span>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::bvh {

// bvh4 / bvh8: a binned-SAH BVH2 collapsed to Width-wide nodes, traced by the
// kernel BuildOptions::wide_isa selects.
template <int Width>
std::unique_ptr<Accelerator> make_wide_accelerator(const TriangleMesh& mesh, const BuildOptions& options);
// bvh4 / bvh8 from a .rtaccel file's bytes (wide_serialize.hpp); throws
// InvalidStructure.
template <int Width>
std::unique_ptr<Accelerator> load_wide_accelerator(std::span<const std::byte> bytes, const BuildOptions& options);

}  // namespace rtaccel::bvh
