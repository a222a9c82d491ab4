// A procedural closed mesh: a subdivided icosahedron pushed onto the unit
// sphere and displaced along the radius by a fixed sum of sines, spec
// "sphere[:SUBDIVISIONS]". It stands in for a large real mesh (a scanned
// statue, say) where none has been downloaded: one connected, watertight
// surface with smooth bumps at several scales, unlike the triangle soups of
// uniform:N and clustered:N.
#pragma once

#include <cstdint>
#include <string>

#include "rtaccel/mesh.hpp"

namespace rtaccel::gen {

// Every edge of the icosahedron is cut into `subdivisions` segments, so the
// mesh has 20 * subdivisions^2 triangles and 10 * subdivisions^2 + 2
// vertices. Neighbouring triangles share their vertices (indices, not copies):
// the mesh is closed, each edge belongs to exactly two triangles.
inline constexpr unsigned kDefaultSphereSubdivisions = 224;  // 1,003,520 triangles
inline constexpr unsigned kMaxSphereSubdivisions = 1500;     // 45,000,000 triangles

// The triangle count of displaced_sphere(subdivisions).
constexpr std::size_t sphere_triangle_count(unsigned subdivisions) {
  return std::size_t{20} * subdivisions * subdivisions;
}

// The displaced sphere; radius between about 0.8 and 1.2, centred on the
// origin; triangles wound counter-clockwise seen from outside. subdivisions
// must be in [1, kMaxSphereSubdivisions] (std::invalid_argument otherwise).
TriangleMesh displaced_sphere(unsigned subdivisions = kDefaultSphereSubdivisions);

// True when `spec` is "sphere" or starts with "sphere:".
bool is_procedural_mesh_spec(const std::string& spec);

// The mesh for "sphere" (the default subdivision) or "sphere:SUBDIVISIONS".
// Throws std::invalid_argument naming the spec when it is malformed.
TriangleMesh procedural_mesh(const std::string& spec);

}  // namespace rtaccel::gen
