// Ray sets for tracing and benchmarking: primary, diffuse, shadow, random.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::gen {

enum class RayKind { primary, diffuse, shadow, random };

RayKind parse_ray_kind(const std::string& name);  // throws std::invalid_argument
const char* to_string(RayKind kind);

struct RayOptions {
  unsigned width = 256;
  unsigned height = 256;
  std::uint64_t seed = 1;
};

// width*height rays for the mesh. primary: a pinhole camera outside the
// bounding box looking at its centre. diffuse: one cosine-weighted bounce
// from each primary hit (a random ray for a primary miss). shadow: from each
// primary hit toward a point light, tmax just short of the light. random:
// origins uniform in the box, directions uniform on the sphere.
// `accel` must be built over `mesh`; it finds the primary hits.
std::vector<Ray> generate_rays(RayKind kind, const TriangleMesh& mesh, const Accelerator& accel,
                               const RayOptions& options);

}  // namespace rtaccel::gen
