// The module's Mesh: a mesh its accelerators and scenes can share
// (bvh8-compact reads it in place).
#pragma once

#include <memory>

#include "rtaccel/mesh.hpp"

namespace rtaccel::python {

struct Mesh {
  std::shared_ptr<const TriangleMesh> mesh;
};

}  // namespace rtaccel::python
