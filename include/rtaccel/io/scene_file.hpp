// Scene files: meshes placed as instances, read from a JSON scene file or
// from any file with a node hierarchy that Assimp reads (glTF 2.0 above
// all), and built into a committed two-level rtaccel::Scene. The JSON shape,
// and how a glTF's nodes become instances, are in docs/file-formats.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/io/io_error.hpp"
#include "rtaccel/mesh.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::io {

// One placement of a mesh.
struct SceneInstance {
  std::uint32_t mesh = 0;          // index into SceneDescription::meshes
  Transform3x4 object_to_world;    // row-major 3x4, finite and invertible
  std::uint32_t id = 0;            // what the instance's hits report as inst; below 0xFFFFFFFF
  std::uint32_t mask = 0xFFFFFFFFu;
};

// A scene as its file states it: the meshes in the file's order and their
// placements. A mesh no instance names is loaded but is not part of the
// scene that build_scene makes.
struct SceneDescription {
  std::vector<TriangleMesh> meshes;
  std::vector<SceneInstance> instances;
};

// Reads a scene file, by extension: ".json" (any case) is a JSON scene file,
// anything else is imported with Assimp, one instance per (node, mesh) pair.
// Every problem is an IoError whose one-line message names the file and the
// field, mesh, instance or node at fault.
SceneDescription load_scene_file(const std::filesystem::path& file);

// The two readers load_scene_file chooses between.
SceneDescription read_scene_json(const std::filesystem::path& file);
SceneDescription import_scene(const std::filesystem::path& file);

// A committed scene built from a description: one bottom-level Scene per
// mesh that has an instance (holding that mesh alone, as a view of the
// description's arrays), instanced by one top-level Scene.
//
// The top-level scene names each instance by its index in
// description->instances (Hit::inst), since the file's ids need not be
// unique, and every bottom-level scene reports its one mesh as geom 0.
// to_file_hit turns such a hit into the file's terms: geom = the mesh's
// index, inst = the instance's id.
struct BuiltScene {
  std::shared_ptr<const SceneDescription> description;  // kept alive for the views
  std::shared_ptr<const Scene> scene;                   // the top level, committed
  // Per mesh of the description: its bottom-level scene, or null for a mesh
  // that is not in the scene (no instance, or no valid triangle).
  std::vector<std::shared_ptr<const Scene>> mesh_scenes;

  // The whole two-level structure: the top level's instances,
  // instanced_triangles, top_level_nodes and top_level_ms; meshes,
  // triangles and builds of the bottom levels (one copy of each mesh in the
  // scene); bytes and commit_ms of both levels together.
  SceneStats stats() const;

  Hit to_file_hit(const Hit& scene_hit) const;
  void to_file_hits(std::span<Hit> hits) const;  // in place

  // The world-space corners of the triangle a hit of `scene` names (not a
  // file-terms hit: those name instances by id, which may repeat); false for
  // a miss or a hit that names nothing in the description.
  bool world_triangle(const Hit& scene_hit, std::array<Vec3f, 3>& corners) const;

  // The scene as the ray generators and the renderer see it: its world box,
  // its closest hits (scene terms) and world_triangle. Refers to *this.
  gen::TraceTarget trace_target() const;
};

// Builds and commits the scene. `options` apply to every bottom-level
// structure (options.build.accel, threads, ...) and the top level. Instances
// of a mesh without a valid triangle are left out: nothing can hit them.
// Throws SceneError (or InvalidOptions) when the core refuses the input.
BuiltScene build_scene(SceneDescription description, const SceneOptions& options = {});

}  // namespace rtaccel::io
