// What a commit leaves for queries: the enabled entries of a scene with their
// world boxes and a BVH2 over those boxes. Immutable once built, except that
// a later commit may refit a mesh's structure in place (queries and commits
// of one scene never overlap).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/node.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel {

enum class EntryKind : std::uint8_t { mesh, user, instance };

// A user geometry's callbacks and the BVH2 over its primitives' boxes.
struct UserLevel {
  std::shared_ptr<const UserGeometry> geometry;
  std::vector<bvh::Bvh2Node> nodes;
  std::vector<std::uint32_t> leaf_order;  // primitive index per leaf slot
  Aabb bounds;                            // of the primitives' boxes
  std::size_t bytes() const {
    return nodes.size() * sizeof(bvh::Bvh2Node) + leaf_order.size() * sizeof(std::uint32_t);
  }
};

struct Scene::Committed {
  struct Entry {
    EntryKind kind = EntryKind::mesh;
    GeometryId geom = 0;               // the geometry's id in this scene
    std::uint32_t mask = 0xFFFFFFFFu;
    bool filtered_closest = false;           // meshes: SceneFilter sees their candidates
    bool filtered_any = false;               //   in closest-hit and in any-hit queries
    std::uint32_t instance_id = kInvalidId;  // instances: what hits report as inst
    bool transformed = false;                // instances: not the identity
    Transform3x4 world_to_object;            // instances
    std::shared_ptr<Accelerator> mesh;       // meshes
    std::shared_ptr<const UserLevel> user;   // user geometries
    std::shared_ptr<const Committed> child;  // instances: the instanced scene as committed
    Aabb world_bounds;                       // exact, before the top level's pad
  };
  std::vector<Entry> entries;  // in the top level's leaf order
  std::vector<bvh::Bvh2Node> top_level;
  Aabb bounds;
  bool has_instances = false;
  std::size_t triangles = 0;            // in this scene's own meshes
  std::size_t instanced_triangles = 0;  // seen through instances
};

}  // namespace rtaccel
