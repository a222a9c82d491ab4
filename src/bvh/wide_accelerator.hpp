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
// bvh8-compact (Width 8 only): the same tree with leaves of triangle ids
// that read the mesh's corners at every test (WideLeaves::index_packs). The
// structure keeps `mesh` alive; mesh_copy_bytes is what it took to copy it
// (0 when it is the caller's own), for AccelStats.
template <int Width>
std::unique_ptr<Accelerator> make_compact_wide_accelerator(std::shared_ptr<const TriangleMesh> mesh,
                                                           const BuildOptions& options, std::size_t mesh_copy_bytes);
// bvh4 / bvh8 from a .rtaccel file's bytes (wide_serialize.hpp); throws
// InvalidStructure.
template <int Width>
std::unique_ptr<Accelerator> load_wide_accelerator(std::span<const std::byte> bytes, const BuildOptions& options);

}  // namespace rtaccel::bvh
