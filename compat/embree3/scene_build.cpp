// Scene commit: each RTCScene keeps one core rtaccel::Scene and brings it up
// to date with its geometries. The static triangle and quad geometries (the
// scene is not dynamic, the geometry's quality is not REFIT) are merged into
// one core mesh, as Embree builds one BVH over a scene's static triangles: a
// scene of many small meshes then traces one structure instead of a top
// level and a structure per mesh. Every other triangle or quad geometry
// becomes a mesh of its own (a quad is Embree's triangle pair, core
// triangles 2p and 2p + 1), a user geometry the core's UserGeometry over the
// application's callbacks, an instance a core instance with the instance's
// Embree id as its id. New vertex positions refit where the scene is dynamic
// or the geometry's quality is REFIT (the core's rebuild policy rebuilds a
// tree that degraded too far), else rebuild.
#include <algorithm>
#include <cstring>
#include <limits>

#include "errors.hpp"
#include "scene.hpp"
#include "traverse_scene.hpp"
#include "user_geometry.hpp"

namespace rtaccel::embree3 {
namespace {

bool is_mesh(const Geometry& g) { return g.type == RTC_GEOMETRY_TYPE_TRIANGLE || g.type == RTC_GEOMETRY_TYPE_QUAD; }

bool has_mesh_buffers(const Geometry& g) {
  return g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0) && g.find_buffer(RTC_BUFFER_TYPE_VERTEX, 0);
}

Vec3f read_vertex(const BufferView& view, std::size_t i) {
  float xyz[3];
  std::memcpy(xyz, view.element(i), sizeof xyz);
  return {xyz[0], xyz[1], xyz[2]};
}

std::vector<Vec3f> read_positions(const Geometry& g) {
  const BufferView& vertex = *g.find_buffer(RTC_BUFFER_TYPE_VERTEX, 0);
  std::vector<Vec3f> positions(vertex.count);
  for (std::size_t i = 0; i < vertex.count; ++i) positions[i] = read_vertex(vertex, i);
  return positions;
}

// The geometry's triangles in core order: a triangle geometry's primitive p
// is core triangle p, a quad's two halves are 2p and 2p + 1.
TriangleMesh read_mesh(const Geometry& g) {
  TriangleMesh mesh;
  mesh.positions = read_positions(g);
  const BufferView& index = *g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0);
  const bool quad = g.type == RTC_GEOMETRY_TYPE_QUAD;
  mesh.indices.reserve(index.count * (quad ? 2 : 1));
  for (std::size_t p = 0; p < index.count; ++p) {
    for (int half = 0; half < (quad ? 2 : 1); ++half) {
      std::array<std::uint32_t, 3> triangle;
      for (int c = 0; c < 3; ++c) triangle[c] = read_index(index, p, quad ? kQuadCorners[half][c] : c);
      mesh.indices.push_back(triangle);  // an index out of range makes the triangle invalid
    }
  }
  return mesh;
}

}  // namespace

const SceneAccel* instanceable(const Geometry& g) {
  if (!g.instanced_scene) return nullptr;
  const SceneAccel* child = g.instanced_scene->accel.get();
  if (!child || !child->core || child->has_instances || child->bounds.is_empty()) return nullptr;
  return child;
}

namespace {

SceneOptions core_options(const Scene& scene) {
  SceneOptions options;
  options.build.accel = "bvh8";
  options.build.threads = scene.device->config.threads;
  if (scene.quality == RTC_BUILD_QUALITY_HIGH) options.build.sah_bins = 32;
  return options;
}

// Adds the geometry to the core scene; kInvalidId where there is nothing to
// add (a mesh without buffers, an instance of nothing instanceable, a type
// without data).
std::uint32_t add_to_core(rtaccel::Scene& core, const Geometry& g, unsigned embree_id) {
  if (is_mesh(g)) return has_mesh_buffers(g) ? core.add_mesh(read_mesh(g)) : kInvalidId;
  if (g.type == RTC_GEOMETRY_TYPE_USER) {
    if (g.user_primitive_count == 0 || !g.bounds_function || !g.intersect_function) return kInvalidId;
    return core.add_user_geometry(make_user_geometry(g, embree_id));
  }
  if (g.type == RTC_GEOMETRY_TYPE_INSTANCE) {
    if (!instanceable(g)) return kInvalidId;
    try {
      return core.add_instance(g.instanced_scene->accel->core, to_core_transform(g.local_to_world), g.mask, embree_id);
    } catch (const SceneError&) {
      return kInvalidId;  // a singular or non-finite transform: Embree's rays would hit nothing through it
    }
  }
  return kInvalidId;
}

CoreGeometryInfo info_of(const Geometry& g, unsigned embree_id) {
  CoreGeometryInfo info;
  info.embree_id = embree_id;
  info.type = g.type;
  info.intersect_filter = g.intersect_filter;
  info.occluded_filter = g.occluded_filter;
  info.user_data = g.user_data;
  if (is_mesh(g)) {
    info.index = *g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0);
    info.vertex = *g.find_buffer(RTC_BUFFER_TYPE_VERTEX, 0);
  }
  info.user_intersect = g.intersect_function;
  info.user_occluded = g.occluded_function;
  return info;
}

// Where a geometry that is already in the core scene needs no new entry:
// the same object, its topology unchanged, and for an instance the same
// core scene placed.
bool keeps_entry(const CoreSlot& slot, const Geometry& g) {
  if (slot.geometry != &g || slot.core_id == kInvalidId || g.topology_version != slot.topology_version) return false;
  if (g.type == RTC_GEOMETRY_TYPE_USER) return g.version == slot.version;  // its boxes may have changed
  if (g.type != RTC_GEOMETRY_TYPE_INSTANCE) return true;
  const SceneAccel* child = instanceable(g);
  return child && child->core.get() == slot.instanced_core;
}

bool merges(const Scene& scene, const Geometry& g) {
  return is_mesh(g) && g.enabled && has_mesh_buffers(g) && (scene.flags & RTC_SCENE_FLAG_DYNAMIC) == 0 &&
         g.quality != RTC_BUILD_QUALITY_REFIT;
}

// Brings one Embree id's own core entry up to date; a merged geometry has
// none (the merged mesh is synced by sync_merged).
void sync_slot(rtaccel::Scene& core, CoreSlot& slot, const Geometry* g, unsigned embree_id, bool merged,
               bool& refit_wanted) {
  if (merged) {
    if (slot.core_id != kInvalidId) core.remove(slot.core_id);
    slot.core_id = kInvalidId;
  } else if (g && keeps_entry(slot, *g)) {
    if (is_mesh(*g) && g->version != slot.version) {
      try {
        core.update_vertices(slot.core_id, read_positions(*g));
        refit_wanted = refit_wanted || g->quality == RTC_BUILD_QUALITY_REFIT;
      } catch (const SceneError&) {
        core.remove(slot.core_id);  // another vertex count: a new mesh
        slot.core_id = add_to_core(core, *g, embree_id);
      }
    }
    if (g->type == RTC_GEOMETRY_TYPE_INSTANCE) core.set_transform(slot.core_id, to_core_transform(g->local_to_world));
  } else {
    if (slot.core_id != kInvalidId) core.remove(slot.core_id);
    // A disabled mesh gets no structure until it is enabled.
    slot.core_id = g && (g->enabled || !is_mesh(*g)) ? add_to_core(core, *g, embree_id) : kInvalidId;
  }
  slot.geometry = g;
  slot.version = g ? g->version.load() : 0;
  slot.topology_version = g ? g->topology_version.load() : 0;
  slot.instanced_accel = g ? instanceable(*g) : nullptr;
  slot.instanced_core = slot.instanced_accel ? slot.instanced_accel->core.get() : nullptr;
  if (!g || merged || slot.core_id == kInvalidId) return;
  core.set_mask(slot.core_id, g->mask);
  if (is_mesh(*g)) core.set_filtered(slot.core_id, g->intersect_filter != nullptr, g->occluded_filter != nullptr);
  if (g->enabled)
    core.enable(slot.core_id);
  else
    core.disable(slot.core_id);
}

// The merged mesh: rebuilt when its members or their topology changed,
// updated in place when only vertices moved.
void sync_merged(Scene& scene, const std::vector<Scene::MergedMember>& members, bool vertices_moved) {
  rtaccel::Scene& core = *scene.core;
  const bool same_members = members == scene.merged_members && scene.merged_core_id != kInvalidId;
  if (same_members && !vertices_moved) return;
  TriangleMesh merged;
  for (const Scene::MergedMember& member : members) {
    TriangleMesh part = read_mesh(*member.geometry);
    const auto base = static_cast<std::uint32_t>(merged.positions.size());
    merged.positions.insert(merged.positions.end(), part.positions.begin(), part.positions.end());
    for (auto triangle : part.indices) {
      // An index out of range stays out of range of its own part.
      for (std::uint32_t& index : triangle)
        index = index < part.positions.size() ? base + index : std::numeric_limits<std::uint32_t>::max();
      merged.indices.push_back(triangle);
    }
  }
  if (same_members) {
    try {
      core.update_vertices(scene.merged_core_id, merged.positions);
      return;
    } catch (const SceneError&) {
      // A member with another vertex count: the merged mesh is made anew.
    }
  }
  if (scene.merged_core_id != kInvalidId) core.remove(scene.merged_core_id);
  scene.merged_core_id = members.empty() ? kInvalidId : core.add_mesh(std::move(merged));
  scene.merged_members = members;
}

std::uint32_t mesh_triangles(const Geometry& g) {
  const std::size_t primitives = g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0)->count;
  return static_cast<std::uint32_t>(g.type == RTC_GEOMETRY_TYPE_QUAD ? 2 * primitives : primitives);
}

}  // namespace

SceneAccel::~SceneAccel() {
  try {
    device->memory_changed(-bytes);
  } catch (...) {
    // Freeing never fails.
  }
}

HitGeometry SceneAccel::geometry_of(const Hit& core_hit) const {
  const SceneAccel* owner = this;
  if (core_hit.inst != kInvalidId) owner = core_hit.inst < instanced.size() ? instanced[core_hit.inst].get() : nullptr;
  if (!owner) return {};
  if (core_hit.geom == owner->merged_core_id) {
    const auto after = std::upper_bound(owner->merged_parts.begin(), owner->merged_parts.end(), core_hit.prim,
                                        [](std::uint32_t prim, const MergedPart& part) { return prim < part.first_triangle; });
    if (after == owner->merged_parts.begin()) return {};
    const MergedPart& part = *(after - 1);
    return {&part.info, core_hit.prim - part.first_triangle, part.mask};
  }
  if (core_hit.geom >= owner->geometries.size()) return {};
  return {&owner->geometries[core_hit.geom], core_hit.prim, 0xFFFFFFFFu};
}

std::shared_ptr<const SceneAccel> commit_core_scene(Scene& scene) {
  if (!scene.core || scene.core_quality != scene.quality) {
    scene.core = std::make_shared<rtaccel::Scene>(core_options(scene));
    scene.core_quality = scene.quality;
    scene.core_slots.clear();
    scene.merged_members.clear();
    scene.merged_core_id = kInvalidId;
  }
  rtaccel::Scene& core = *scene.core;
  scene.core_slots.resize(std::max(scene.core_slots.size(), scene.geometries.size()));
  bool refit_wanted = (scene.flags & RTC_SCENE_FLAG_DYNAMIC) != 0;
  std::vector<Scene::MergedMember> members;
  bool merged_vertices_moved = false;
  for (std::size_t id = 0; id < scene.core_slots.size(); ++id) {
    const Geometry* g = id < scene.geometries.size() ? scene.geometries[id].get() : nullptr;
    CoreSlot& slot = scene.core_slots[id];
    const bool merged = g && merges(scene, *g);
    if (merged) {
      members.push_back({static_cast<unsigned>(id), g, g->topology_version.load()});
      merged_vertices_moved = merged_vertices_moved || slot.geometry != g || g->version != slot.version;
    }
    sync_slot(core, slot, g, static_cast<unsigned>(id), merged, refit_wanted);
  }
  sync_merged(scene, members, merged_vertices_moved);
  if (scene.merged_core_id != kInvalidId) {
    // The core tests the union of the parts' masks; each part's own, with
    // its filters, runs in the candidate callback.
    unsigned mask = 0;
    bool masked = false, intersect_filters = false, occluded_filters = false;
    for (const Scene::MergedMember& member : members) {
      mask |= member.geometry->mask;
      masked = masked || member.geometry->mask != 0xFFFFFFFFu;
      intersect_filters = intersect_filters || member.geometry->intersect_filter;
      occluded_filters = occluded_filters || member.geometry->occluded_filter;
    }
    core.set_mask(scene.merged_core_id, mask);
    core.set_filtered(scene.merged_core_id, masked || intersect_filters, masked || occluded_filters);
  }
  RebuildPolicy policy;
  if (!refit_wanted) policy.mode = RebuildPolicy::Mode::always_rebuild;
  core.set_rebuild_policy(policy);
  scene.device->arena.execute([&] { core.commit(); });

  auto accel = std::make_shared<SceneAccel>(*scene.device);
  accel->core = scene.core;
  accel->context_filter = (scene.flags & RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION) != 0;
  accel->bounds = core.bounds();
  accel->merged_core_id = scene.merged_core_id;
  std::uint32_t first_triangle = 0;
  bool masked = false, intersect_filters = false, occluded_filters = false;
  for (const Scene::MergedMember& member : scene.merged_members) {
    const Geometry& g = *member.geometry;
    accel->merged_parts.push_back({first_triangle, info_of(g, member.embree_id), g.mask});
    first_triangle += mesh_triangles(g);
    masked = masked || g.mask != 0xFFFFFFFFu;
    intersect_filters = intersect_filters || g.intersect_filter;
    occluded_filters = occluded_filters || g.occluded_filter;
  }
  accel->filters_closest = masked || intersect_filters;
  accel->filters_any = masked || occluded_filters;
  for (std::size_t id = 0; id < scene.core_slots.size(); ++id) {
    const CoreSlot& slot = scene.core_slots[id];
    if (slot.core_id == kInvalidId) continue;
    const Geometry& g = *slot.geometry;
    if (accel->geometries.size() <= slot.core_id) accel->geometries.resize(slot.core_id + 1);
    accel->geometries[slot.core_id] = info_of(g, static_cast<unsigned>(id));
    accel->filters_closest = accel->filters_closest || g.intersect_filter;
    accel->filters_any = accel->filters_any || g.occluded_filter;
    accel->has_user_geometry = accel->has_user_geometry || g.type == RTC_GEOMETRY_TYPE_USER;
    if (g.type != RTC_GEOMETRY_TYPE_INSTANCE || !g.enabled) continue;
    if (accel->instanced.size() <= id) accel->instanced.resize(id + 1);
    accel->instanced[id] = g.instanced_scene->accel;
    accel->has_instances = true;
    accel->filters_closest = accel->filters_closest || accel->instanced[id]->filters_closest;
    accel->filters_any = accel->filters_any || accel->instanced[id]->filters_any;
    accel->has_user_geometry = accel->has_user_geometry || accel->instanced[id]->has_user_geometry;
  }
  for (std::size_t id = 0; id < scene.geometries.size(); ++id) {
    const Geometry* g = scene.geometries[id].get();
    PointQueryGeometry point_geometry;
    if (g && g->enabled && make_point_query_geometry(*g, static_cast<unsigned>(id), point_geometry))
      accel->point_queries.geometries.push_back(std::move(point_geometry));
  }
  const auto bytes = static_cast<std::ptrdiff_t>(core.stats().bytes);
  scene.device->memory_changed(bytes);
  accel->bytes = bytes;
  return accel;
}

}  // namespace rtaccel::embree3
