// Embree 3's side of the animation and the forest: a mesh whose vertices
// move, refitted or rebuilt each frame, and instances of a few meshes whose
// transforms change. Both trace like the other tracers (the Accelerator
// interface, one rtcIntersect1 per ray over the same oneTBB split), and
// both report hits as rtaccel's Scene does (prim in its mesh, geom and inst).
//
// Compiled with Embree (embree_dynamic.cpp) or as stubs that throw
// (embree_unavailable.cpp); this header itself needs no Embree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "bench/embree_tracer.hpp"
#include "rtaccel/accelerator.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::bench {

enum class EmbreeUpdate {
  // Scene build quality LOW (Embree's two-level structure, the one that
  // honours a geometry's own quality) and the geometry's
  // RTC_BUILD_QUALITY_REFIT: the first commit builds, every later one refits.
  refit,
  // options.quality for the scene and the geometry: every commit builds anew.
  rebuild,
};

class EmbreeMovingMesh : public Accelerator {
 public:
  // Copies the positions (one per vertex of the mesh) into Embree's vertex
  // buffer, then rtcUpdateGeometryBuffer, rtcCommitGeometry, rtcCommitScene.
  virtual void move_vertices(std::span<const Vec3f> positions) = 0;
  // What Embree's device holds (its memory monitor): structures and buffers.
  virtual std::size_t device_bytes() const = 0;
};

std::unique_ptr<EmbreeMovingMesh> make_embree_moving_mesh(const TriangleMesh& mesh, const EmbreeOptions& options,
                                                          EmbreeUpdate update);

struct EmbreePlacement {
  std::uint32_t mesh = 0;  // index into the meshes
  Transform3x4 object_to_world;
};

// One RTCScene per mesh and an RTC_GEOMETRY_TYPE_INSTANCE per placement in a
// top-level scene of build quality options.quality, which also holds
// `ground` (geometry 0; empty: none). Hits as rtaccel's Scene with the ground
// added first and placement i added with instance id i: the ground's hits
// have geom 0 and inst kInvalidId, an instance's geom 0 and inst i.
class EmbreeInstances : public Accelerator {
 public:
  // Every placement's new transform, in the order of creation; then
  // rtcCommitGeometry on each and rtcCommitScene on the top level.
  virtual void set_transforms(std::span<const Transform3x4> object_to_world) = 0;
  virtual std::size_t device_bytes() const = 0;
};

std::unique_ptr<EmbreeInstances> make_embree_instances(std::span<const TriangleMesh> meshes,
                                                       std::span<const EmbreePlacement> placements,
                                                       const TriangleMesh& ground, const EmbreeOptions& options);

}  // namespace rtaccel::bench
