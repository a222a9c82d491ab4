#pragma once

#include <memory>
#include <string>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

// Any Bvh2, whichever builder made it, behind the Accelerator interface;
// refittable where its leaves hold whole triangles.
std::unique_ptr<Accelerator> make_bvh2_accelerator(std::string name, Bvh2 bvh, const TriangleMesh& mesh,
                                                   const BuildOptions& options, double build_ms, bool refittable);

}  // namespace rtaccel::bvh
