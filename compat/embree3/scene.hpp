// RTCScene: attached geometries by id, flags, build quality, and the
// structure its last commit built (SceneAccel), which every query reads.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "geometry.hpp"
#include "point_query.hpp"
#include "ref_counted.hpp"
#include "rtaccel/scene.hpp"
#include "transform.hpp"

namespace rtaccel::embree3 {

// What a query needs of one geometry of the core scene (by its core id),
// copied at commit so that a later change without a new commit cannot pull
// data from under a running query.
struct CoreGeometryInfo {
  unsigned embree_id = RTC_INVALID_GEOMETRY_ID;
  RTCGeometryType type = RTC_GEOMETRY_TYPE_TRIANGLE;
  RTCFilterFunctionN intersect_filter = nullptr;
  RTCFilterFunctionN occluded_filter = nullptr;
  void* user_data = nullptr;
  // Triangles and quads: the buffers a hit's Ng is computed from.
  BufferView index, vertex;
  // User geometry.
  RTCIntersectFunctionN user_intersect = nullptr;
  RTCOccludedFunctionN user_occluded = nullptr;
};

// A static mesh geometry inside the scene's merged core mesh: its triangles
// are core triangles [first_triangle, first_triangle + count).
struct MergedPart {
  std::uint32_t first_triangle = 0;
  CoreGeometryInfo info;
  unsigned mask = 0xFFFFFFFFu;
};

// Where a core hit lands in Embree's terms: the geometry, the primitive's
// core index within that geometry's own triangles, and the geometry's mask
// where the core has not tested it (a merged part).
struct HitGeometry {
  const CoreGeometryInfo* info = nullptr;
  std::uint32_t prim = 0;
  unsigned mask = 0xFFFFFFFFu;
};

// One commit of an RTCScene. The geometry lives in the core rtaccel::Scene
// (bvh8 per mesh, a top level over meshes, user geometries and instances);
// this is what the layer adds to translate its hits into Embree's.
struct SceneAccel {
  explicit SceneAccel(Device& device_) : device(&device_) {}
  ~SceneAccel();
  SceneAccel(const SceneAccel&) = delete;
  SceneAccel& operator=(const SceneAccel&) = delete;

  Ref<Device> device;
  std::shared_ptr<const rtaccel::Scene> core;  // the scene's core scene, as this commit left it
  std::vector<CoreGeometryInfo> geometries;    // by core geometry id
  std::uint32_t merged_core_id = kInvalidId;    // the merged static meshes' core mesh
  std::vector<MergedPart> merged_parts;         // by first_triangle
  // By the instance's Embree id (the core instance id): the instanced scene's
  // commit at this commit, whose geometries a hit through it names.
  std::vector<std::shared_ptr<const SceneAccel>> instanced;
  Aabb bounds;
  bool has_instances = false;
  bool has_user_geometry = false;  // here or in an instanced scene: queries set current_query()
  // Whether closest-hit / any-hit queries need the core's candidate
  // callback: a filter function, or masks inside the merged mesh, here or
  // in an instanced scene.
  bool filters_closest = false, filters_any = false;
  bool context_filter = false;  // RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION
  std::ptrdiff_t bytes = 0;     // reported to the memory monitor
  PointQueries point_queries;   // every enabled geometry, by attachment order

  // The geometry a core hit names (through its instance, or this scene's
  // own); info is null for none.
  HitGeometry geometry_of(const Hit& core_hit) const;
};

// What the last commit did with one Embree geometry id.
struct CoreSlot {
  const Geometry* geometry = nullptr;
  std::uint64_t version = 0, topology_version = 0;
  std::uint32_t core_id = kInvalidId;            // in the core scene; kInvalidId: not there
  const SceneAccel* instanced_accel = nullptr;   // instances: the child's commit last seen
  const rtaccel::Scene* instanced_core = nullptr;
};

struct Scene final : RefCounted {
  explicit Scene(Device& device);
  ~Scene() override;

  Ref<Device> device;
  RTCSceneFlags flags = RTC_SCENE_FLAG_NONE;
  RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM;

  std::mutex mutex;                        // attach/detach and commit
  std::vector<Ref<Geometry>> geometries;   // by id; empty where free
  std::set<unsigned> free_ids;             // below geometries.size(); the lowest is reused first
  bool attachments_changed = true;         // since the last commit
  // The core scene and what each Embree id became in it; made again when
  // the scene's build quality changes.
  std::shared_ptr<rtaccel::Scene> core;
  RTCBuildQuality core_quality = RTC_BUILD_QUALITY_MEDIUM;
  std::vector<CoreSlot> core_slots;  // by Embree id
  // The static triangle and quad geometries, merged into one core mesh (as
  // Embree builds one BVH over a scene's static triangles): the members as
  // the last commit merged them, and the mesh's core id.
  struct MergedMember {
    unsigned embree_id;
    const Geometry* geometry;
    std::uint64_t topology_version;
    bool operator==(const MergedMember&) const = default;
  };
  std::vector<MergedMember> merged_members;
  std::uint32_t merged_core_id = kInvalidId;

  // Written by commit, read by queries (which Embree forbids during a commit).
  std::shared_ptr<const SceneAccel> accel;

  // Builds (or refits) when something changed since the last commit.
  void commit();
};

inline Scene* from_handle(RTCScene handle) { return reinterpret_cast<Scene*>(handle); }
inline RTCScene to_handle(Scene* scene) { return reinterpret_cast<RTCScene>(scene); }

// The structure a query runs on; throws INVALID_OPERATION for a scene that was
// never committed.
const SceneAccel& committed_accel(const Scene& scene);

// Brings the core scene up to date with the scene's geometries and commits
// it (the caller holds scene.mutex): new and re-bound geometries are added,
// moved vertices refit or rebuild by the scene's flags and the geometries'
// quality, instances follow their transforms and instanced scenes.
std::shared_ptr<const SceneAccel> commit_core_scene(Scene& scene);

// The commit an instance geometry can place: a committed, non-empty scene
// without instances of its own (one level, as RTC_MAX_INSTANCE_LEVEL_COUNT 1
// allows); null for anything else, which the instance then does not place.
const SceneAccel* instanceable(const Geometry& g);

}  // namespace rtaccel::embree3
