// Point queries (rtcPointQuery): what one commit's geometries offer them.
//
// Embree's contract (doc/src/api/rtcPointQuery.md,
// rtcSetGeometryPointQueryFunction.md): every primitive whose box meets the
// query domain gets the callbacks, the query's own first and then the
// geometry's; a callback may shrink query->radius (in world space) and
// returns true when it did, and the walk then culls with the new radius. The
// domain is the sphere of that radius, carried into an instance's space by
// the instance transform: still a sphere under a similarity transform
// (rotation, translation, uniform scale), else the box around the ellipsoid
// it becomes. Instances push their id and transforms onto the caller's
// RTCPointQueryContext while their primitives' callbacks run; a callback may
// push its own and call rtcPointQuery again (instancing by the application).
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <mutex>
#include <vector>

#include "geometry.hpp"
#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::embree3 {

struct SceneAccel;

// One enabled geometry as the commit left it.
struct PointQueryGeometry {
  unsigned embree_id = RTC_INVALID_GEOMETRY_ID;
  RTCGeometryType type = RTC_GEOMETRY_TYPE_TRIANGLE;
  RTCPointQueryFunction callback = nullptr;  // rtcSetGeometryPointQueryFunction
  // Triangles and quads.
  BufferView index, vertex;
  // User geometry.
  unsigned user_primitive_count = 0;
  RTCBoundsFunction bounds = nullptr;
  void* bounds_user_data = nullptr;
  // Instances.
  Transform3x4 local_to_world, world_to_local;
  std::shared_ptr<const SceneAccel> instanced;

  std::size_t primitive_count() const;
};

// A binned-SAH BVH over every primitive's box (an instance is one primitive,
// its world box); leaves name (geometry, primitive) pairs.
struct PointQueryIndex {
  struct Entry {
    std::uint32_t geometry;  // in PointQueries::geometries
    std::uint32_t primitive;
  };
  std::vector<bvh::Bvh2Node> nodes;
  std::vector<Entry> entries;  // in leaf order
};

class PointQueries {
 public:
  std::vector<PointQueryGeometry> geometries;

  // Built at the first point query on the commit, from the buffers and
  // bounds callbacks as they are then (real Embree takes them at commit; an
  // application that changes them after committing breaks both).
  const PointQueryIndex& index(unsigned threads) const;  // threads: for the build (0: all)

 private:
  mutable std::once_flag built_;
  mutable std::unique_ptr<PointQueryIndex> index_;
};

// The geometry as point queries see it, or false where they see nothing
// (no buffers, no bounds callback, an instance of nothing instanceable or
// with a singular transform).
bool make_point_query_geometry(const Geometry& g, unsigned embree_id, PointQueryGeometry& out);

}  // namespace rtaccel::embree3
