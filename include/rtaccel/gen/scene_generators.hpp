// Procedural scenes, usable wherever a mesh path is: "uniform:N[:SEED]" and
// "clustered:N[:SEED]".
#pragma once

#include <cstdint>
#include <string>

#include "rtaccel/mesh.hpp"

namespace rtaccel::gen {

// N small random triangles whose centroids are uniform in the unit cube.
TriangleMesh uniform_triangles(std::size_t count, std::uint64_t seed);
// N small random triangles whose centroids fall in Gaussian clusters inside the unit cube.
TriangleMesh clustered_triangles(std::size_t count, std::uint64_t seed);

// True when `spec` names a generated scene rather than a file.
bool is_scene_spec(const std::string& spec);
// A generated scene for a spec, or the imported file for a path. Throws
// rtaccel::io::IoError (a file) or std::invalid_argument (a malformed spec).
TriangleMesh load_mesh(const std::string& spec_or_path);

}  // namespace rtaccel::gen
