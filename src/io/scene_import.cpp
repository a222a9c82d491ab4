// Scenes from files with a node hierarchy (glTF 2.0, FBX, COLLADA, ...),
// through the same hardened Assimp import as import_mesh: every Assimp mesh
// becomes one mesh of the description (Assimp's order), and every node that
// names a mesh places it with the node's world transform, the product of the
// transforms from the root down. docs/file-formats.md ("Scenes from
// glTF") states the rules.
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include "detail/assimp_reader.hpp"
#include "detail/scene_checks.hpp"
#include "detail/text_scan.hpp"
#include "rtaccel/io/scene_file.hpp"

namespace rtaccel::io {
namespace {

namespace fs = std::filesystem;
using detail::printable;
using detail::to_string;

// An affine map in double, row-major 3x4, as Transform3x4.
using Affine = std::array<double, 12>;

constexpr Affine kIdentity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

// parent * local, both affine.
Affine compose(const Affine& parent, const Affine& local) {
  Affine out{};
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 4; ++column) {
      double sum = column == 3 ? parent[row * 4 + 3] : 0.0;
      for (int k = 0; k < 3; ++k) sum += parent[row * 4 + k] * local[k * 4 + column];
      out[row * 4 + column] = sum;
    }
  return out;
}

std::string node_name(const aiNode& node) {
  const std::string name(node.mName.C_Str(), node.mName.length);
  return name.empty() ? "(unnamed)" : "\"" + printable(name) + "\"";
}

}  // namespace

SceneDescription import_scene(const fs::path& file) {
  const detail::AssimpScene imported = detail::read_assimp_scene(file);
  SceneDescription description;
  // No polygon anywhere: nothing any instance could show.
  if (imported.scene == nullptr) return description;
  const aiScene& scene = *imported.scene;

  description.meshes.resize(scene.mNumMeshes);
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    // Each mesh is a structure of its own: the 32-bit limits apply per mesh.
    const std::uint64_t triangles = detail::count_triangles(file, mesh, m);
    if (triangles >= kInvalidPrim)
      throw IoError(file, "mesh " + to_string(m) + ": too many triangles for 32-bit triangle indices: " +
                              to_string(triangles));
    description.meshes[m].positions.reserve(mesh.mNumVertices);
    description.meshes[m].indices.reserve(static_cast<std::size_t>(triangles));
    detail::append_mesh(file, mesh, m, description.meshes[m]);
  }

  if (scene.mRootNode == nullptr) throw IoError(file, "Assimp returned a scene without a root node");
  struct Pending {
    const aiNode* node;
    Affine parent_world;
  };
  // Depth first, children in order, with a stack of its own: a deep
  // hierarchy cannot overflow the call stack.
  std::vector<Pending> stack{{scene.mRootNode, kIdentity}};
  std::unordered_set<const aiNode*> seen;
  while (!stack.empty()) {
    const Pending pending = stack.back();
    stack.pop_back();
    const aiNode& node = *pending.node;
    if (!seen.insert(&node).second)
      throw IoError(file, "node " + node_name(node) + " appears twice in the node hierarchy");
    const aiMatrix4x4& t = node.mTransformation;
    if (t.d1 != 0 || t.d2 != 0 || t.d3 != 0 || t.d4 != 1)
      throw IoError(file, "node " + node_name(node) + ": its transform is projective, not affine");
    const Affine local{t.a1, t.a2, t.a3, t.a4, t.b1, t.b2, t.b3, t.b4, t.c1, t.c2, t.c3, t.c4};
    const Affine world = compose(pending.parent_world, local);

    if (node.mNumMeshes > 0 && node.mMeshes == nullptr)
      throw IoError(file, "node " + node_name(node) + " has no mesh index array");
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      const unsigned mesh = node.mMeshes[k];
      if (mesh >= scene.mNumMeshes)
        throw IoError(file, "node " + node_name(node) + " names mesh " + to_string(mesh) + " but the file has " +
                                to_string(scene.mNumMeshes));
      SceneInstance instance;
      instance.mesh = mesh;
      for (int e = 0; e < 12; ++e) instance.object_to_world.m[e] = static_cast<float>(world[e]);
      if (const auto problem = detail::transform_problem(instance.object_to_world))
        throw IoError(file, "node " + node_name(node) + " (mesh " + to_string(mesh) + "): its world transform " +
                                *problem);
      if (description.instances.size() >= kInvalidId - 1) throw IoError(file, "too many instances");
      instance.id = static_cast<std::uint32_t>(description.instances.size());
      description.instances.push_back(instance);
    }

    if (node.mNumChildren > 0 && node.mChildren == nullptr)
      throw IoError(file, "node " + node_name(node) + " has no child array");
    for (unsigned c = node.mNumChildren; c-- > 0;) {
      if (node.mChildren[c] == nullptr) throw IoError(file, "node " + node_name(node) + " has a missing child");
      stack.push_back({node.mChildren[c], world});
    }
  }
  return description;
}

}  // namespace rtaccel::io
