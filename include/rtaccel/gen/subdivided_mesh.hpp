// A real mesh made larger by midpoint subdivision, spec
// "subdivided:LEVELS:FILE": every triangle of FILE split into 4 at its edge
// midpoints, LEVELS times, so 4^LEVELS times the triangles on the same
// surface. It gives scaling runs a real mesh's structure (one connected
// surface, uneven triangle sizes, large empty regions) at 1M or 4M triangles
// where the downloaded meshes have 50k to 90k.
#pragma once

#include <cstddef>
#include <string>

#include "rtaccel/mesh.hpp"

namespace rtaccel::gen {

inline constexpr unsigned kMaxSubdivisionLevels = 6;
// The largest mesh subdivided_mesh() builds: 2^28 triangles (the result
// alone takes over 9 GiB).
inline constexpr std::size_t kMaxSubdividedTriangles = std::size_t{1} << 28;

// One level of midpoint subdivision: triangle (a, b, c) becomes (a, ab, ca),
// (ab, b, bc), (ca, bc, c) and (ab, bc, ca), in that order, all wound like
// the original; triangle i's children are 4i .. 4i+3. The midpoint of a
// vertex pair is a vertex of its own, computed once (a * 0.5f + b * 0.5f)
// and shared by every triangle with that edge, so a mesh whose triangles
// share vertex indices stays closed; an edge of two equal indices keeps that
// vertex. The input's positions come first, unchanged, then the midpoints.
// Throws std::invalid_argument when a triangle has an index out of range
// or the result would exceed kMaxSubdividedTriangles or 2^32 vertices.
TriangleMesh subdivide(const TriangleMesh& mesh, unsigned levels = 1);

struct SubdividedMeshSpec {
  unsigned levels = 0;
  std::string file;  // a mesh file or another scene spec
};

// True when `spec` starts with "subdivided:".
bool is_subdivided_mesh_spec(const std::string& spec);

// Splits "subdivided:LEVELS:FILE"; LEVELS is a decimal integer from 0 to
// kMaxSubdivisionLevels, FILE is everything after the second colon (it may
// contain colons). Throws std::invalid_argument naming the spec.
SubdividedMeshSpec parse_subdivided_mesh_spec(const std::string& spec);

// The mesh of "subdivided:LEVELS:FILE": FILE loaded with load_mesh() (a mesh
// file, or any scene spec) and subdivided LEVELS times. Throws
// std::invalid_argument (malformed spec, result too large) or
// rtaccel::io::IoError (FILE missing or unreadable).
TriangleMesh subdivided_mesh(const std::string& spec);

}  // namespace rtaccel::gen
