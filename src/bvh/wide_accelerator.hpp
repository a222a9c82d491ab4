#pragma once

#include <memory>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::bvh {

// bvh4 / bvh8: a binned-SAH BVH2 collapsed to Width-wide nodes, traced by the
// kernel BuildOptions::wide_isa selects.
template <int Width>
std::unique_ptr<Accelerator> make_wide_accelerator(const TriangleMesh& mesh, const BuildOptions& options);

}  // namespace rtaccel::bvh
