#pragma once

#include <memory>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::grid {

std::unique_ptr<Accelerator> make_grid_accelerator(const TriangleMesh& mesh, const BuildOptions& options);

}  // namespace rtaccel::grid
