// Mesh import through Assimp (OBJ, PLY ascii/binary, OFF, STL, glTF, ...).
#pragma once

#include <filesystem>

#include "rtaccel/io/io_error.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::io {

// Reads every mesh of the file. Polygons are fan-triangulated in file order
// (polygon v0 v1 ... vk gives (v0,v1,v2), (v0,v2,v3), ...); points and lines
// are skipped; vertices are never welded. Several meshes in one file are
// concatenated in Assimp's mesh order (see docs/mesh-import.md).
// Throws IoError naming the file on any failure.
TriangleMesh import_mesh(const std::filesystem::path& file);

// Writes a Wavefront OBJ with one `v` line per position and one `f` line per
// triangle, in order, so import_mesh gives back the same triangles.
void write_obj(const TriangleMesh& mesh, const std::filesystem::path& file);

}  // namespace rtaccel::io
