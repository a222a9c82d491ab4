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
#include "ref_counted.hpp"
#include "rtaccel/bvh/bvh2.hpp"
#include "transform.hpp"

namespace rtaccel::embree3 {

// Which geometry primitive a BVH triangle came from. A quad v0 v1 v2 v3 is
// Embree's triangle pair (v0, v1, v3) and (v2, v3, v1); on the second one the
// quad's (u, v) is (1 - u', 1 - v') of the triangle's barycentrics.
struct TrianglePrim {
  std::uint32_t geom_id;
  std::uint32_t prim_id;
  std::uint32_t quad_half;  // 0: a triangle; 1, 2: first or second half of a quad
};

// What a query needs of a geometry, copied at commit so that a later change
// without a new commit cannot pull data from under a running query.
struct GeometryInfo {
  unsigned mask = 0xFFFFFFFFu;
  RTCFilterFunctionN intersect_filter = nullptr;
  RTCFilterFunctionN occluded_filter = nullptr;
  void* user_data = nullptr;
};

struct SceneAccel;

struct InstanceInfo {
  std::uint32_t geom_id;
  unsigned mask;
  Affine3 world_to_local;
  std::shared_ptr<const SceneAccel> child;  // the instanced scene as last committed
  Aabb bounds;                              // world space
};

// The triangles and quads of all enabled geometries, in one BVH.
struct TriangleLevel {
  bvh::Bvh2 bvh;
  std::vector<TrianglePrim> leaf_prims;  // in the BVH's leaf order
  // Triangles validation left out (degenerate, index out of range, not
  // finite): a refit stays exact only while every one of them stays invalid.
  std::vector<TrianglePrim> dropped;
  // Sum of the node boxes' areas when built: refits that let it grow past
  // kRefitAreaGrowth times this rebuild instead (boxes of moved triangles
  // overlap more and more, and traversal slows down).
  double built_node_area = 0;
  // Exact box of the kept triangles' corners (node boxes may be padded by the
  // builder, and rtcGetSceneBounds must report the geometry's own bounds).
  Aabb bounds;
};
inline constexpr double kRefitAreaGrowth = 2.0;

struct SceneAccel {
  explicit SceneAccel(Device& device_) : device(&device_) {}
  ~SceneAccel();
  SceneAccel(const SceneAccel&) = delete;
  SceneAccel& operator=(const SceneAccel&) = delete;

  Ref<Device> device;
  // Shared with the next commit when no triangle geometry changed.
  std::shared_ptr<const TriangleLevel> triangles;
  std::vector<GeometryInfo> geometries;  // by geometry id
  // Enabled instances, with a BVH over their world boxes.
  std::vector<bvh::Bvh2Node> instance_nodes;
  std::vector<InstanceInfo> instances;  // in leaf order
  Aabb bounds;
  bool context_filter = false;  // RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION
  std::ptrdiff_t bytes = 0;     // reported to the memory monitor
};

// What the last commit saw of one geometry id.
struct CommittedGeometry {
  const Geometry* geometry = nullptr;
  std::uint64_t version = 0, topology_version = 0;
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
  std::vector<CommittedGeometry> committed;  // by id, as the last commit saw them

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

enum class TriangleUpdate { keep, refit, rebuild };

// Builds the structure from the scene's current geometries (the caller holds
// scene.mutex). The triangle level of `previous` (may be null) is reused or
// refitted as `update` says; a refit that meets a non-finite vertex rebuilds.
std::shared_ptr<const SceneAccel> build_scene_accel(Scene& scene, const SceneAccel* previous, TriangleUpdate update);

}  // namespace rtaccel::embree3
