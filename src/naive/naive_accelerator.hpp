#pragma once

#include <memory>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::naive {

std::unique_ptr<Accelerator> make_naive_accelerator(const TriangleMesh& mesh, const BuildOptions& options);

}  // namespace rtaccel::naive
