// Ray sets for tracing and benchmarking: primary, diffuse, shadow, random.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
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

// width*height rays for the mesh (or a TraceTarget, below). primary: a pinhole camera outside the
// bounding box looking at its centre. diffuse: one cosine-weighted bounce
// from each primary hit (a random ray for a primary miss). shadow: from each
// primary hit toward a point light, tmax just short of the light. random:
// origins uniform in the box, directions uniform on the sphere.
// `accel` must be built over `mesh`; it finds the primary hits.
std::vector<Ray> generate_rays(RayKind kind, const TriangleMesh& mesh, const Accelerator& accel,
                               const RayOptions& options);

// The world-space corners of the triangle a hit names; false when it names
// none (a miss, an index out of range).
using HitTriangle = std::function<bool(const Hit& hit, std::array<Vec3f, 3>& corners)>;

// A mesh's HitTriangle: triangle hit.prim of `mesh`.
bool mesh_triangle(const TriangleMesh& mesh, const Hit& hit, std::array<Vec3f, 3>& corners);

// What the rays are aimed at, for geometry other than one mesh (a scene):
// the box to place the rays around (a world box), the closest hits of a
// batch of rays, and the triangle a hit names, from which the secondary rays
// take their origin and normal.
struct TraceTarget {
  Aabb bounds;
  std::function<void(std::span<const Ray> rays, std::span<Hit> hits)> intersect;
  HitTriangle triangle;
};

// The target of a mesh and a structure built over it; refers to both.
// generate_rays(kind, mesh, accel, options) is
// generate_rays(kind, mesh_target(mesh, accel), options).
TraceTarget mesh_target(const TriangleMesh& mesh, const Accelerator& accel);

std::vector<Ray> generate_rays(RayKind kind, const TraceTarget& target, const RayOptions& options);

}  // namespace rtaccel::gen
