// Mesh import through Assimp 5.2. docs/mesh-import.md describes the
// behaviour; this comment explains the structure.
//
// import_mesh
//   1. checks the file itself (exists, regular, readable, not empty) and its
//      extension (one Assimp knows);
//   2. for PLY, OFF and glTF, reads the file into memory and checks its
//      structure (guard_ply / guard_off / guard_gltf, in ply_guard.cpp,
//      off_guard.cpp and gltf_guard.cpp) before Assimp sees it: Assimp 5.2's
//      readers for these formats allocate whatever a header claims, trust
//      list lengths and strip lengths, overflow a line buffer or the stack,
//      clamp or drop bad faces silently, or misread some valid files. The
//      guards reject the inputs that would crash, hang, allocate out of
//      proportion or be misread; PLY and OFF are then parsed by Assimp from
//      the checked buffer (for PLY, one it reads correctly);
//   3. imports with no post-processing, rejects scenes whose meshes are not
//      structurally sound, then runs aiProcess_ValidateDataStructure before
//      any index is used;
//   4. concatenates the meshes in Assimp's order, fan-triangulating each
//      polygon (v0,v1,v2), (v0,v2,v3), ... and checking every index itself.
//
// Steps 1 to 3 are read_assimp_scene, which import_scene (scene_import.cpp)
// shares; write_obj is in obj_writer.cpp.
#include "rtaccel/io/mesh_import.hpp"

#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/importerdesc.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cstdint>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

#include "detail/assimp_reader.hpp"
#include "detail/file_access.hpp"
#include "detail/format_guards.hpp"
#include "detail/text_scan.hpp"

namespace rtaccel::io {
namespace {

namespace fs = std::filesystem;
using detail::LineReader;
using detail::lowercase;
using detail::printable;
using detail::read_file_bytes;
using detail::split_words;
using detail::to_string;

// Checks that `file` is an existing, readable, non-empty regular file and
// returns its size.
std::uint64_t check_input_file(const fs::path& file) {
  std::ifstream in;
  const std::uint64_t size = detail::open_regular_file(file, in);
  if (size == 0) throw IoError(file, "empty file: no mesh to import");
  return size;
}

// True for an OBJ that states nothing but comments, blank lines and grouping
// or material statements: a deliberately empty file (write_obj writes one for
// an empty mesh), as opposed to some other file Assimp found no mesh in.
bool is_empty_obj(const fs::path& file, std::uint64_t size) {
  const std::string data = read_file_bytes(file, size);
  LineReader lines(data, 0);
  while (lines.next()) {
    const auto words = split_words(lines.line());
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    if (keyword[0] == '#') continue;
    if (keyword == "o" || keyword == "g" || keyword == "s" || keyword == "mtllib" || keyword == "usemtl") continue;
    return false;
  }
  return true;
}

// Opens regular files only: a mesh that names a FIFO, a device or a
// directory (an OBJ's mtllib, a glTF buffer URI) cannot make the import hang.
class RegularFilesOnlyIOSystem : public Assimp::DefaultIOSystem {
 public:
  bool Exists(const char* path) const override { return is_regular_file_path(path); }

  Assimp::IOStream* Open(const char* path, const char* mode) override {
    if (mode == nullptr || mode[0] != 'r' || !is_regular_file_path(path)) return nullptr;
    return DefaultIOSystem::Open(path, mode);
  }

 private:
  static bool is_regular_file_path(const char* path) {
    if (path == nullptr) return false;
    std::error_code ec;
    return fs::is_regular_file(fs::path(path), ec);
  }
};

// Which importers claim an extension (lowercase, no dot).
int importers_claiming(const Assimp::Importer& importer, const std::string& extension) {
  int claimants = 0;
  for (std::size_t i = 0; i < importer.GetImporterCount(); ++i) {
    const aiImporterDesc* desc = importer.GetImporterInfo(i);
    if (desc == nullptr || desc->mFileExtensions == nullptr) continue;
    std::istringstream list(desc->mFileExtensions);
    std::string ext;
    while (list >> ext)
      if (lowercase(ext) == extension) {
        ++claimants;
        break;
      }
  }
  return claimants;
}

// Assimp's error text as one line, with the in-memory pseudo file name
// replaced by the real one.
std::string assimp_error(const fs::path& file, std::string message, const char* hint) {
  if (hint != nullptr) {
    const std::string pseudo = std::string("$$$___magic___$$$.") + hint;
    for (std::size_t at; (at = message.find(pseudo)) != std::string::npos;)
      message.replace(at, pseudo.size(), file.filename().string());
  }
  std::string out = printable(message, 300);
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out.empty() ? "unknown error" : out;
}

// Checks the pointers and counts that Assimp's own validation dereferences
// before checking them.
void check_scene_structure(const fs::path& file, const aiScene& scene) {
  if (scene.mNumMeshes > 0 && scene.mMeshes == nullptr) throw IoError(file, "Assimp returned a corrupt scene");
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh* mesh = scene.mMeshes[m];
    if (mesh == nullptr) throw IoError(file, "Assimp returned a corrupt scene (mesh " + to_string(m) + " missing)");
    if (mesh->mNumFaces > 0 && mesh->mFaces == nullptr)
      throw IoError(file, "Assimp returned a corrupt scene (mesh " + to_string(m) + " has no face array)");
    if (mesh->mNumVertices > 0 && mesh->mVertices == nullptr)
      throw IoError(file, "mesh " + to_string(m) + " has no vertex positions");
  }
}

}  // namespace

namespace detail {

std::uint64_t count_triangles(const fs::path& file, const aiMesh& mesh, unsigned index) {
  std::uint64_t triangles = 0;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices >= 3 && face.mIndices == nullptr)
      throw IoError(file, "face " + to_string(f) + " of mesh " + to_string(index) + " has no index array");
    if (face.mNumIndices >= 3) triangles += face.mNumIndices - 2;
  }
  return triangles;
}

void append_mesh(const fs::path& file, const aiMesh& mesh, unsigned index, TriangleMesh& out) {
  const auto base = static_cast<std::uint32_t>(out.positions.size());
  for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
    const aiVector3D& p = mesh.mVertices[v];
    out.positions.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
  }
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices < 3) continue;  // points and lines have no area
    for (unsigned k = 0; k < face.mNumIndices; ++k)
      if (face.mIndices[k] >= mesh.mNumVertices)
        throw IoError(file, "face " + to_string(f) + " of mesh " + to_string(index) + " has vertex index " +
                                to_string(face.mIndices[k]) + " but the mesh has " + to_string(mesh.mNumVertices) +
                                " vertices");
    const std::uint32_t v0 = base + face.mIndices[0];
    for (unsigned k = 1; k + 1 < face.mNumIndices; ++k)
      out.indices.push_back({v0, base + face.mIndices[k], base + face.mIndices[k + 1]});
  }
}

}  // namespace detail

namespace {

TriangleMesh convert_scene(const fs::path& file, const aiScene& scene) {
  // Count first, so the limits are checked before anything is allocated.
  std::uint64_t vertex_total = 0, triangle_total = 0;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    vertex_total += scene.mMeshes[m]->mNumVertices;
    triangle_total += detail::count_triangles(file, *scene.mMeshes[m], m);
  }
  // Vertex indices are uint32; triangle indices must stay below kInvalidPrim.
  if (vertex_total > std::uint64_t{0xFFFFFFFF} + 1)
    throw IoError(file, "too many vertices for 32-bit indices: " + to_string(vertex_total));
  if (triangle_total >= kInvalidPrim)
    throw IoError(file, "too many triangles for 32-bit triangle indices: " + to_string(triangle_total));

  TriangleMesh out;
  out.positions.reserve(static_cast<std::size_t>(vertex_total));
  out.indices.reserve(static_cast<std::size_t>(triangle_total));
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) detail::append_mesh(file, *scene.mMeshes[m], m, out);
  return out;
}

}  // namespace

TriangleMesh import_mesh(const std::filesystem::path& file) {
  const detail::AssimpScene imported = detail::read_assimp_scene(file);
  if (imported.scene == nullptr) return TriangleMesh{};
  return convert_scene(file, *imported.scene);
}

detail::AssimpScene detail::read_assimp_scene(const std::filesystem::path& file) {
  const std::uint64_t size = check_input_file(file);

  AssimpScene result;
  result.importer = std::make_unique<Assimp::Importer>();
  Assimp::Importer& importer = *result.importer;
  const std::string extension = lowercase(file.extension().string());
  if (extension.size() < 2)
    throw IoError(file, "no file extension: the mesh format is chosen by extension (.obj, .ply, .off, .stl, .gltf, "
                        ".glb, ...)");
  const std::string ext = extension.substr(1);
  if (!importer.IsExtensionSupported(extension))
    throw IoError(file, "unsupported file extension \"" + printable(extension) +
                            "\" (Assimp reads .obj, .ply, .off, .stl, .gltf, .glb, .fbx, .dae, .3ds and more)");

  // PLY and OFF are read from memory after their guard; for an extension
  // several importers claim (.gltf, .glb, .xml), Assimp falls back to content
  // sniffing, which could reach the PLY or OFF reader unguarded.
  std::string guarded;
  const char* hint = nullptr;
  if (ext == "ply") {
    guarded = detail::guard_ply(file, read_file_bytes(file, size));
    hint = "ply";
  } else if (ext == "off") {
    guarded = read_file_bytes(file, size);
    detail::guard_off(file, guarded);
    hint = "off";
  } else if (importers_claiming(importer, ext) > 1) {
    const std::string head = lowercase(detail::read_file_head(file, 3));
    if (head == "ply" || head == "off")
      throw IoError(file, "the content looks like " + std::string(head == "ply" ? "PLY" : "OFF") +
                              " but the extension is " + printable(extension) + "; rename the file");
  }
  if (ext == "gltf" || ext == "glb") detail::guard_gltf(file, read_file_bytes(file, size));

  importer.SetIOHandler(new RegularFilesOnlyIOSystem);  // the importer owns it
  // Formats with skeletons but no meshes would otherwise get made-up geometry.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);

  const aiScene* scene = nullptr;
  try {
    // No post-processing: no triangulation (fans are made below, in a known
    // order), no welding, no sorting. Validation comes after the checks below.
    scene = hint != nullptr ? importer.ReadFileFromMemory(guarded.data(), guarded.size(), 0, hint)
                            : importer.ReadFile(file.string(), 0);
    if (scene == nullptr)
      throw IoError(file, "Assimp cannot read it: " + assimp_error(file, importer.GetErrorString(), hint));
    if (scene->mNumMeshes == 0) {
      if (ext == "obj" && is_empty_obj(file, size)) return result;
      throw IoError(file, "Assimp found no meshes in it");
    }
    check_scene_structure(file, *scene);

    // Meshes of points or lines only, and no polygons anywhere: nothing to
    // validate or triangulate. (Assimp's validation rejects face-less meshes.)
    bool any_faces = false;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) any_faces = any_faces || scene->mMeshes[m]->mNumFaces > 0;
    if (!any_faces) return result;

    scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure);
    if (scene == nullptr)
      throw IoError(file, "Assimp's validation rejects it: " + assimp_error(file, importer.GetErrorString(), hint));
  } catch (const IoError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw IoError(file, "out of memory while Assimp read it");
  } catch (const std::exception& e) {
    throw IoError(file, "Assimp failed: " + assimp_error(file, e.what(), hint));
  } catch (...) {
    throw IoError(file, "Assimp failed with an unknown exception");
  }
  result.scene = scene;
  return result;
}

}  // namespace rtaccel::io
