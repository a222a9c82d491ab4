// Scenes: many meshes, a user's own primitives and instances of other scenes,
// committed into a two-level structure and queried as one.
//
// Each mesh gets its own bottom-level structure, made by make_accelerator
// (bvh8 by default), so a scene traces through the same structures and
// kernels as a single mesh. The top level is a binned-SAH BVH2 over the world
// boxes of the scene's enabled entries: its meshes, its user geometries and
// its instances. An instance places another committed scene (all its meshes
// and user geometries) with a 3x4 affine transform: one copy of the geometry,
// many placements ("two-level BVH", as tinybvh's TLAS/BLAS or Embree's
// instances). One level of instancing: a scene that holds instances cannot
// itself be instanced.
//
// Animation: after update_vertices (or vertices_changed for a mesh that views
// the caller's arrays), commit() refits that mesh's structure or rebuilds it,
// as the scene's RebuildPolicy says; a changed transform only rebuilds the top
// level, which is cheap (it holds one box per entry).
//
// Threads: queries are const and may run from any number of threads at once.
// Nothing may change a scene (add, update, commit) while it is queried, nor
// commit a scene while a scene that instances it is queried.
//
// Order of commits: an instancing scene takes the instanced scene's boxes at
// its own commit, but a commit that refits the instanced scene's meshes
// changes them in place (that is what keeps a refit allocation-free). So
// after committing an instanced scene, commit the scenes that instance it
// before querying them again (as Embree asks); until then their answers for
// that instance may miss the moved geometry.
//
// Errors: every call that gets bad input (a singular or non-finite
// transform, an unknown geometry id, a vertex update of the wrong size, an
// instance of an uncommitted, empty or instancing scene) throws SceneError
// naming the geometry, and the scene stays as it was: a failed commit leaves
// the last committed state intact and traceable.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/geometry.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel {

class SceneError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

using GeometryId = std::uint32_t;

// A 3x4 affine transform, row-major, object to world: world = M * (x, y, z, 1).
struct Transform3x4 {
  std::array<float, 12> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

  static Transform3x4 identity() { return {}; }
  Vec3f point(Vec3f p) const {
    return {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3], m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
            m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
  }
  Vec3f vector(Vec3f v) const {
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[4] * v.x + m[5] * v.y + m[6] * v.z,
            m[8] * v.x + m[9] * v.y + m[10] * v.z};
  }
  bool is_identity() const { return m == identity().m; }
};

// The caller's own vertex and index arrays, read in place (never copied into
// the scene): the caller keeps them alive, unchanged between vertices_changed
// and commit, for as long as the scene holds the mesh. Strides are in bytes;
// a vertex is three floats at its stride, a triangle three uint32 indices.
struct MeshView {
  const float* vertices = nullptr;
  std::size_t vertex_count = 0;
  std::size_t vertex_stride = 3 * sizeof(float);
  const std::uint32_t* indices = nullptr;
  std::size_t triangle_count = 0;
  std::size_t index_stride = 3 * sizeof(std::uint32_t);
};

// A user's own primitives, as Embree's RTC_GEOMETRY_TYPE_USER: the scene
// builds a BVH over their boxes and calls back for the primitives a ray
// reaches. Callbacks run on the querying threads, concurrently.
struct UserGeometry {
  std::size_t primitive_count = 0;
  // The primitive's box; an empty or non-finite box leaves it out.
  std::function<Aabb(std::uint32_t primitive)> bounds;
  // The closest hit of `ray` on the primitive with ray.tmin <= t <= ray.tmax:
  // returns true and fills hit.t, hit.u, hit.v, or returns false. On entry
  // hit.geom and hit.inst name this geometry and the instance the ray came
  // through (kInvalidId for none); prim is the scene's to fill.
  std::function<bool(const Ray& ray, std::uint32_t primitive, Hit& hit)> intersect;
  // Whether the primitive blocks `ray` within [tmin, tmax]; when empty,
  // intersect answers it.
  std::function<bool(const Ray& ray, std::uint32_t primitive)> occluded;
};

// A filter on a scene's triangle hits (rtaccel/hit_filter.hpp), as Embree's
// geometry and context filter functions. accept(context, ray, candidate) sees
// each candidate on a mesh marked with set_filtered (on every mesh when
// every_mesh is set) with candidate.prim, .geom and .inst filled, t in the
// caller's units, and the ray in the mesh's own space: through an instance,
// the caller's ray moved by the instance's inverse transform. User
// geometries filter in their own callbacks.
struct SceneFilter {
  HitFilter filter;
  bool every_mesh = false;
};

// When a commit refits a moved mesh's structure and when it rebuilds it.
struct RebuildPolicy {
  enum class Mode { refit_or_rebuild, always_refit, always_rebuild };
  Mode mode = Mode::refit_or_rebuild;
  // refit_or_rebuild: refit, then rebuild where the refitted SAH cost exceeds
  // this factor times the cost right after the last build. See
  // docs/scenes.md for the measurement behind the default.
  double max_sah_growth = 1.1;
};

struct SceneOptions {
  BuildOptions build;  // every mesh's bottom-level structure, and the threads of batch queries
  RebuildPolicy rebuild;
};

// What a commit did, and the state of each structure.
struct SceneStats {
  std::size_t meshes = 0, user_geometries = 0, instances = 0;  // enabled, as committed
  std::size_t triangles = 0;           // in this scene's own meshes (one copy each)
  std::size_t instanced_triangles = 0;  // seen through instances: sum over instances of their scene's triangles
  std::size_t top_level_nodes = 0;
  std::size_t bytes = 0;               // the scene's structures: bottom levels and the top level
  double commit_ms = 0;                // the last commit
  double top_level_ms = 0;             // of which building the top level
  std::size_t refits = 0, rebuilds = 0;  // of moved meshes in the last commit
  std::size_t builds = 0;                // of new meshes in the last commit
};

class Scene {
 public:
  explicit Scene(SceneOptions options = {});
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Geometry. Ids count from 0 in the order of the calls and are not reused.
  GeometryId add_mesh(TriangleMesh mesh);  // the scene keeps this copy
  GeometryId add_mesh(const MeshView& view);
  GeometryId add_user_geometry(UserGeometry geometry);
  // An instance of `scene` as that scene is committed when this scene
  // commits. id is what hits report as Hit::inst.
  GeometryId add_instance(std::shared_ptr<const Scene> scene, const Transform3x4& object_to_world,
                          std::uint32_t mask = 0xFFFFFFFFu, std::uint32_t id = 0);

  // Changes, applied at the next commit.
  void update_vertices(GeometryId mesh, std::span<const Vec3f> positions);  // same count; an owned mesh
  void vertices_changed(GeometryId mesh);                                    // a view's arrays changed in place
  void set_transform(GeometryId instance, const Transform3x4& object_to_world);
  void set_mask(GeometryId geometry, std::uint32_t mask);
  // Whether a SceneFilter sees the mesh's candidates in closest-hit and in any-hit queries.
  void set_filtered(GeometryId mesh, bool closest_hit, bool any_hit);
  void enable(GeometryId geometry);
  void disable(GeometryId geometry);
  void remove(GeometryId geometry);

  // Builds what changed. Queries see nothing of the changes before it.
  void commit();
  bool committed() const;

  // Queries on the last commit. Rays whose mask shares no bit with a
  // geometry's or instance's mask pass through it. A hit names the triangle
  // (prim, within its mesh, or the user primitive), the geometry id (geom:
  // in the scene that holds the mesh, the instanced scene for a hit through
  // an instance) and the instance's id (inst; kInvalidId for this scene's own
  // geometry). Among hits at the same distance, the lowest (inst, geom, prim)
  // wins. Throws SceneError before the first commit.
  Hit intersect(const Ray& ray, std::uint32_t mask = 0xFFFFFFFFu) const;
  bool occluded(const Ray& ray, std::uint32_t mask = 0xFFFFFFFFu) const;
  // The same with a filter on the candidates of filtered meshes (SceneFilter).
  Hit intersect(const Ray& ray, std::uint32_t mask, const SceneFilter& filter) const;
  bool occluded(const Ray& ray, std::uint32_t mask, const SceneFilter& filter) const;
  // Batches, over BuildOptions::threads threads; masks is empty (all ones)
  // or one per ray.
  void intersect(std::span<const Ray> rays, std::span<Hit> hits, std::span<const std::uint32_t> masks = {}) const;
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded,
                std::span<const std::uint32_t> masks = {}) const;

  SceneStats stats() const;
  // The structure of one mesh as last committed (its sah_cost and
  // sah_cost_at_build show what refitting did to it).
  AccelStats mesh_stats(GeometryId mesh) const;
  Aabb bounds() const;  // world box of the committed scene
  const SceneOptions& options() const;
  // The policy for the commits that follow (the build options stay).
  void set_rebuild_policy(const RebuildPolicy& policy);

  struct Committed;  // the immutable result of a commit

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace rtaccel
