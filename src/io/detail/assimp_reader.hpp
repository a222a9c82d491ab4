// The hardened Assimp import shared by import_mesh (meshes concatenated) and
// import_scene (meshes placed by the node hierarchy): the file checked and
// guarded, imported without post-processing, its structure checked, then
// aiProcess_ValidateDataStructure (docs/mesh-import.md). Internal: not
// installed.
#pragma once

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <cstdint>
#include <filesystem>
#include <memory>

#include "rtaccel/mesh.hpp"

namespace rtaccel::io::detail {

struct AssimpScene {
  std::unique_ptr<Assimp::Importer> importer;  // owns *scene
  // Null when the file holds no polygon at all (a point cloud, an empty
  // OBJ): an empty result, never validated, so nothing in it may be used.
  const aiScene* scene = nullptr;
};

// Throws IoError naming the file on any failure.
AssimpScene read_assimp_scene(const std::filesystem::path& file);

// The triangles mesh `index` of a validated scene fans into, after checking
// that every polygon has its index array.
std::uint64_t count_triangles(const std::filesystem::path& file, const aiMesh& mesh, unsigned index);

// Appends the mesh's vertices, then its polygons fan-triangulated in order
// (points and lines skipped), checking every index. The caller has checked
// that the totals fit 32-bit indices.
void append_mesh(const std::filesystem::path& file, const aiMesh& mesh, unsigned index, TriangleMesh& out);

}  // namespace rtaccel::io::detail
