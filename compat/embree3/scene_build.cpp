// Scene commit: each RTCScene keeps one core rtaccel::Scene and brings it up
// to date with its geometries. A triangle or quad geometry becomes a mesh
// (a quad is Embree's triangle pair, core triangles 2p and 2p + 1), a user
// geometry the core's UserGeometry over the application's callbacks, an
// instance a core instance with the instance's Embree id as its id. New
// vertex positions refit where the scene is dynamic or the geometry's
// quality is REFIT (the core's rebuild policy rebuilds a tree that degraded
// too far), else rebuild.
#include <cstring>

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

Transform3x4 to_transform(const Affine3& a) {
  Transform3x4 t;
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 4; ++column) t.m[row * 4 + column] = a.m[row][column];
  return t;
}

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
      return core.add_instance(g.instanced_scene->accel->core, to_transform(g.local_to_world), g.mask, embree_id);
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

// Brings one Embree id's core entry up to date.
void sync_slot(rtaccel::Scene& core, CoreSlot& slot, const Geometry* g, unsigned embree_id, bool& refit_wanted) {
  if (g && keeps_entry(slot, *g)) {
    if (is_mesh(*g) && g->version != slot.version) {
      try {
        core.update_vertices(slot.core_id, read_positions(*g));
        refit_wanted = refit_wanted || g->quality == RTC_BUILD_QUALITY_REFIT;
      } catch (const SceneError&) {
        core.remove(slot.core_id);  // another vertex count: a new mesh
        slot.core_id = add_to_core(core, *g, embree_id);
      }
    }
    if (g->type == RTC_GEOMETRY_TYPE_INSTANCE) core.set_transform(slot.core_id, to_transform(g->local_to_world));
  } else {
    if (slot.core_id != kInvalidId) core.remove(slot.core_id);
    slot.core_id = g ? add_to_core(core, *g, embree_id) : kInvalidId;
  }
  slot.geometry = g;
  slot.version = g ? g->version.load() : 0;
  slot.topology_version = g ? g->topology_version.load() : 0;
  slot.instanced_accel = g ? instanceable(*g) : nullptr;
  slot.instanced_core = slot.instanced_accel ? slot.instanced_accel->core.get() : nullptr;
  if (!g || slot.core_id == kInvalidId) return;
  core.set_mask(slot.core_id, g->mask);
  if (is_mesh(*g)) core.set_filtered(slot.core_id, g->intersect_filter || g->occluded_filter);
  if (g->enabled)
    core.enable(slot.core_id);
  else
    core.disable(slot.core_id);
}

}  // namespace

SceneAccel::~SceneAccel() {
  try {
    device->memory_changed(-bytes);
  } catch (...) {
    // Freeing never fails.
  }
}

const CoreGeometryInfo* SceneAccel::geometry_of(std::uint32_t geom, std::uint32_t inst) const {
  const SceneAccel* owner = this;
  if (inst != kInvalidId) owner = inst < instanced.size() ? instanced[inst].get() : nullptr;
  if (!owner || geom >= owner->geometries.size()) return nullptr;
  return &owner->geometries[geom];
}

std::shared_ptr<const SceneAccel> commit_core_scene(Scene& scene) {
  if (!scene.core || scene.core_quality != scene.quality) {
    scene.core = std::make_shared<rtaccel::Scene>(core_options(scene));
    scene.core_quality = scene.quality;
    scene.core_slots.clear();
  }
  rtaccel::Scene& core = *scene.core;
  scene.core_slots.resize(std::max(scene.core_slots.size(), scene.geometries.size()));
  bool refit_wanted = (scene.flags & RTC_SCENE_FLAG_DYNAMIC) != 0;
  for (std::size_t id = 0; id < scene.core_slots.size(); ++id)
    sync_slot(core, scene.core_slots[id], id < scene.geometries.size() ? scene.geometries[id].get() : nullptr,
              static_cast<unsigned>(id), refit_wanted);
  RebuildPolicy policy;
  if (!refit_wanted) policy.mode = RebuildPolicy::Mode::always_rebuild;
  core.set_rebuild_policy(policy);
  scene.device->arena.execute([&] { core.commit(); });

  auto accel = std::make_shared<SceneAccel>(*scene.device);
  accel->core = scene.core;
  accel->context_filter = (scene.flags & RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION) != 0;
  accel->bounds = core.bounds();
  for (std::size_t id = 0; id < scene.core_slots.size(); ++id) {
    const CoreSlot& slot = scene.core_slots[id];
    if (slot.core_id == kInvalidId) continue;
    const Geometry& g = *slot.geometry;
    if (accel->geometries.size() <= slot.core_id) accel->geometries.resize(slot.core_id + 1);
    accel->geometries[slot.core_id] = info_of(g, static_cast<unsigned>(id));
    accel->has_filters = accel->has_filters || g.intersect_filter || g.occluded_filter;
    if (g.type != RTC_GEOMETRY_TYPE_INSTANCE || !g.enabled) continue;
    if (accel->instanced.size() <= id) accel->instanced.resize(id + 1);
    accel->instanced[id] = g.instanced_scene->accel;
    accel->has_instances = true;
    accel->has_filters = accel->has_filters || accel->instanced[id]->has_filters;
  }
  const auto bytes = static_cast<std::ptrdiff_t>(core.stats().bytes);
  scene.device->memory_changed(bytes);
  accel->bytes = bytes;
  return accel;
}

}  // namespace rtaccel::embree3
