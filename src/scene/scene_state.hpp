// The editable side of a Scene: one slot per geometry id, and the last commit.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "committed_scene.hpp"

namespace rtaccel {

namespace scene_detail {

inline const char* kind_name(EntryKind kind) {
  switch (kind) {
    case EntryKind::mesh: return "mesh";
    case EntryKind::user: return "user geometry";
    case EntryKind::instance: return "instance";
  }
  return "geometry";
}

struct GeometrySlot {
  EntryKind kind = EntryKind::mesh;
  bool enabled = true;
  bool removed = false;
  std::uint32_t mask = 0xFFFFFFFFu;
  bool filtered_closest = false, filtered_any = false;  // meshes: a SceneFilter sees their candidates
  // Meshes: an owned copy, or the caller's arrays.
  TriangleMesh owned;
  std::optional<MeshView> view;
  std::shared_ptr<Accelerator> structure;  // as last committed; null before the first build
  bool moved = false;                      // vertices changed since the last commit
  Aabb committed_bounds;                   // the valid triangles' box at the last commit
  // User geometries.
  std::shared_ptr<const UserGeometry> user;
  std::shared_ptr<const UserLevel> user_level;
  // Instances.
  std::shared_ptr<const Scene> scene;
  Transform3x4 object_to_world;
  std::uint32_t instance_id = 0;
};

}  // namespace scene_detail

struct Scene::State {
  SceneOptions options;
  std::vector<scene_detail::GeometrySlot> slots;
  std::shared_ptr<const Committed> committed;
  SceneStats stats;

  scene_detail::GeometrySlot& slot(GeometryId id, const char* operation) {
    if (id >= slots.size() || slots[id].removed)
      throw SceneError(std::string(operation) + ": no geometry " + std::to_string(id) + " in the scene");
    return slots[id];
  }
  scene_detail::GeometrySlot& slot_of_kind(GeometryId id, EntryKind kind, const char* operation) {
    scene_detail::GeometrySlot& found = slot(id, operation);
    if (found.kind != kind)
      throw SceneError(std::string(operation) + ": geometry " + std::to_string(id) + " is a " +
                       scene_detail::kind_name(found.kind) + ", not a " + scene_detail::kind_name(kind));
    return found;
  }
  GeometryId add(scene_detail::GeometrySlot slot) {
    if (slots.size() >= kInvalidId) throw SceneError("scene: too many geometries");
    slots.push_back(std::move(slot));
    return static_cast<GeometryId>(slots.size() - 1);
  }
};

}  // namespace rtaccel
