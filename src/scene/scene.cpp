// Scene: the geometry slots a user edits, and commit(), which turns them into
// a Scene::Committed that queries read. A commit first checks everything
// and builds every new structure and the top level into new objects; only
// then does it refit moved meshes in place and publish the result, so a
// commit that throws leaves the last committed scene as it was.
#include "rtaccel/scene.hpp"

#include <chrono>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "rtaccel/affine.hpp"
#include "scene_state.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"

namespace rtaccel {

using scene_detail::GeometrySlot;
using scene_detail::kind_name;

namespace {

std::string describe(EntryKind kind, GeometryId id) { return std::string(kind_name(kind)) + " " + std::to_string(id); }

TriangleMesh mesh_from_view(const MeshView& view) {
  TriangleMesh mesh;
  mesh.positions.resize(view.vertex_count);
  const auto* vertex_bytes = reinterpret_cast<const unsigned char*>(view.vertices);
  for (std::size_t i = 0; i < view.vertex_count; ++i) std::memcpy(&mesh.positions[i], vertex_bytes + i * view.vertex_stride, 12);
  mesh.indices.resize(view.triangle_count);
  const auto* index_bytes = reinterpret_cast<const unsigned char*>(view.indices);
  for (std::size_t i = 0; i < view.triangle_count; ++i) std::memcpy(mesh.indices[i].data(), index_bytes + i * view.index_stride, 12);
  return mesh;
}

// The exact box of the valid triangles, without allocating.
Aabb valid_bounds(const TriangleMesh& mesh) {
  Aabb box;
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    if (mesh.classify(i) != TriangleFlag::valid) continue;
    for (const std::uint32_t vertex : mesh.indices[i]) box.extend(mesh.positions[vertex]);
  }
  return box;
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Scene::Scene(SceneOptions options) : state_(std::make_unique<State>()) {
  // The same checks as a single mesh's build, before any geometry arrives.
  make_accelerator(TriangleMesh{}, options.build);
  if (!(options.rebuild.max_sah_growth >= 1.0))
    throw InvalidOptions("rebuild policy: max_sah_growth must be at least 1");
  state_->options = std::move(options);
}
Scene::~Scene() = default;

GeometryId Scene::add_mesh(TriangleMesh mesh) {
  GeometrySlot slot;
  slot.owned = std::move(mesh);
  return state_->add(std::move(slot));
}

GeometryId Scene::add_mesh(const MeshView& view) {
  const std::string what = "mesh " + std::to_string(state_->slots.size());
  if (view.vertex_count > 0 && view.vertices == nullptr) throw SceneError(what + ": vertex array is null");
  if (view.triangle_count > 0 && view.indices == nullptr) throw SceneError(what + ": index array is null");
  if (view.vertex_stride < 3 * sizeof(float)) throw SceneError(what + ": vertex stride below 12 bytes");
  if (view.index_stride < 3 * sizeof(std::uint32_t)) throw SceneError(what + ": index stride below 12 bytes");
  GeometrySlot slot;
  slot.view = view;
  return state_->add(std::move(slot));
}

GeometryId Scene::add_user_geometry(UserGeometry geometry) {
  const std::string what = "user geometry " + std::to_string(state_->slots.size());
  if (!geometry.bounds) throw SceneError(what + ": no bounds callback");
  if (!geometry.intersect) throw SceneError(what + ": no intersect callback");
  if (geometry.primitive_count >= kInvalidId) throw SceneError(what + ": more than 2^32 - 2 primitives");
  GeometrySlot slot;
  slot.kind = EntryKind::user;
  slot.user = std::make_shared<const UserGeometry>(std::move(geometry));
  return state_->add(std::move(slot));
}

GeometryId Scene::add_instance(std::shared_ptr<const Scene> scene, const Transform3x4& object_to_world,
                               std::uint32_t mask, std::uint32_t id) {
  const std::string what = "instance " + std::to_string(state_->slots.size());
  if (!scene) throw SceneError(what + ": no scene to instance");
  if (scene.get() == this) throw SceneError(what + ": a scene cannot instance itself");
  if (const auto problem = affine::transform_problem(object_to_world)) throw SceneError(what + ": transform " + *problem);
  GeometrySlot slot;
  slot.kind = EntryKind::instance;
  slot.scene = std::move(scene);
  slot.object_to_world = object_to_world;
  slot.mask = mask;
  slot.instance_id = id;
  return state_->add(std::move(slot));
}

void Scene::update_vertices(GeometryId mesh, std::span<const Vec3f> positions) {
  GeometrySlot& slot = state_->slot_of_kind(mesh, EntryKind::mesh, "update_vertices");
  if (slot.view)
    throw SceneError("update_vertices: mesh " + std::to_string(mesh) +
                     " views the caller's arrays; change them and call vertices_changed");
  if (positions.size() != slot.owned.positions.size())
    throw SceneError("update_vertices: mesh " + std::to_string(mesh) + " has " +
                     std::to_string(slot.owned.positions.size()) + " vertices, the update " +
                     std::to_string(positions.size()));
  slot.owned.positions.assign(positions.begin(), positions.end());
  slot.moved = true;
}

void Scene::vertices_changed(GeometryId mesh) {
  GeometrySlot& slot = state_->slot_of_kind(mesh, EntryKind::mesh, "vertices_changed");
  if (!slot.view)
    throw SceneError("vertices_changed: mesh " + std::to_string(mesh) + " is the scene's own copy; use update_vertices");
  slot.moved = true;
}

void Scene::set_transform(GeometryId instance, const Transform3x4& object_to_world) {
  GeometrySlot& slot = state_->slot_of_kind(instance, EntryKind::instance, "set_transform");
  if (const auto problem = affine::transform_problem(object_to_world))
    throw SceneError("set_transform: instance " + std::to_string(instance) + ": transform " + *problem);
  slot.object_to_world = object_to_world;
}

void Scene::set_mask(GeometryId geometry, std::uint32_t mask) { state_->slot(geometry, "set_mask").mask = mask; }
void Scene::set_filtered(GeometryId mesh, bool closest_hit, bool any_hit) {
  GeometrySlot& slot = state_->slot_of_kind(mesh, EntryKind::mesh, "set_filtered");
  slot.filtered_closest = closest_hit;
  slot.filtered_any = any_hit;
}
void Scene::enable(GeometryId geometry) { state_->slot(geometry, "enable").enabled = true; }
void Scene::disable(GeometryId geometry) { state_->slot(geometry, "disable").enabled = false; }

void Scene::remove(GeometryId geometry) {
  GeometrySlot& slot = state_->slot(geometry, "remove");
  slot = GeometrySlot{};
  slot.removed = true;
}

bool Scene::committed() const { return state_->committed != nullptr; }
const SceneOptions& Scene::options() const { return state_->options; }
void Scene::set_rebuild_policy(const RebuildPolicy& policy) {
  if (!(policy.max_sah_growth >= 1.0)) throw InvalidOptions("rebuild policy: max_sah_growth must be at least 1");
  state_->options.rebuild = policy;
}

void Scene::commit() {
  const auto start = std::chrono::steady_clock::now();
  State& state = *state_;
  SceneStats stats;
  auto next = std::make_shared<Committed>();

  // Everything that can fail, into new objects: the old commit stays whole.
  struct PendingRefit {
    GeometrySlot* slot;
    TriangleMesh view_copy;  // a view's positions, copied; empty for an owned mesh
    const TriangleMesh& mesh() const { return slot->view ? view_copy : slot->owned; }
  };
  std::vector<PendingRefit> refits;
  std::vector<std::pair<GeometrySlot*, std::shared_ptr<Accelerator>>> built;
  std::vector<std::pair<GeometrySlot*, std::shared_ptr<const UserLevel>>> built_users;
  std::vector<std::pair<GeometrySlot*, Aabb>> mesh_bounds;
  const bool refit_allowed = state.options.rebuild.mode != RebuildPolicy::Mode::always_rebuild;

  for (GeometryId id = 0; id < state.slots.size(); ++id) {
    GeometrySlot& slot = state.slots[id];
    if (slot.removed || !slot.enabled) continue;
    Committed::Entry entry;
    entry.kind = slot.kind;
    entry.geom = id;
    entry.mask = slot.mask;
    entry.filtered_closest = slot.filtered_closest;
    entry.filtered_any = slot.filtered_any;
    switch (slot.kind) {
      case EntryKind::mesh: {
        TriangleMesh from_view;
        if (slot.view && (!slot.structure || slot.moved)) from_view = mesh_from_view(*slot.view);
        TriangleMesh& mesh = slot.view ? from_view : slot.owned;
        if (!slot.structure || (slot.moved && !(refit_allowed && slot.structure->can_refit() &&
                                                 mesh.count_valid() == slot.structure->stats().valid_triangles))) {
          entry.mesh = std::shared_ptr<Accelerator>(make_accelerator(mesh, state.options.build));
          built.emplace_back(&slot, entry.mesh);
          ++(slot.structure ? stats.rebuilds : stats.builds);
          entry.world_bounds = valid_bounds(mesh);
        } else if (slot.moved) {
          entry.mesh = slot.structure;
          entry.world_bounds = valid_bounds(mesh);
          refits.push_back({&slot, slot.view ? std::move(mesh) : TriangleMesh{}});
        } else {
          entry.mesh = slot.structure;
          entry.world_bounds = slot.committed_bounds;
        }
        mesh_bounds.emplace_back(&slot, entry.world_bounds);
        stats.triangles += entry.mesh->stats().triangles;
        ++stats.meshes;
        break;
      }
      case EntryKind::user: {
        std::shared_ptr<const UserLevel> level = slot.user_level;
        if (!level) {
          auto fresh = std::make_shared<UserLevel>();
          fresh->geometry = slot.user;
          std::vector<Aabb> boxes(slot.user->primitive_count);
          for (std::size_t i = 0; i < boxes.size(); ++i) boxes[i] = slot.user->bounds(static_cast<std::uint32_t>(i));
          BuildOptions tree_options = state.options.build;
          tree_options.sah_max_leaf_size = 2;
          fresh->nodes = bvh::BinnedSahBuilder(tree_options).build(boxes, fresh->leaf_order);
          for (const std::uint32_t primitive : fresh->leaf_order) fresh->bounds.extend(boxes[primitive]);
          level = fresh;
          built_users.emplace_back(&slot, level);
        }
        entry.user = level;
        entry.world_bounds = level->bounds;
        ++stats.user_geometries;
        break;
      }
      case EntryKind::instance: {
        const std::string what = describe(slot.kind, id);
        const std::shared_ptr<const Committed> child = slot.scene->state_->committed;
        if (!child) throw SceneError(what + ": its scene has never been committed");
        if (child->has_instances)
          throw SceneError(what + ": its scene holds instances itself (one level of instancing is supported)");
        if (child->entries.empty() || child->bounds.is_empty()) throw SceneError(what + ": its scene is empty");
        entry.child = child;
        entry.instance_id = slot.instance_id;
        entry.transformed = !slot.object_to_world.is_identity();
        entry.world_to_object = affine::inverse(slot.object_to_world);
        entry.world_bounds = affine::world_bounds(slot.object_to_world, child->bounds);
        next->has_instances = true;
        stats.instanced_triangles += child->triangles + child->instanced_triangles;
        ++stats.instances;
        break;
      }
    }
    next->entries.push_back(std::move(entry));
  }
  // The top level over the entries' world boxes; leaves of one entry each,
  // since an entry costs a whole structure's walk.
  const auto top_start = std::chrono::steady_clock::now();
  std::vector<Aabb> boxes;
  boxes.reserve(next->entries.size());
  for (const Committed::Entry& entry : next->entries) {
    boxes.push_back(entry.world_bounds);
    next->bounds.extend(entry.world_bounds);
  }
  BuildOptions top_options = state.options.build;
  top_options.sah_max_leaf_size = 1;
  std::vector<std::uint32_t> leaf_order;
  next->top_level = bvh::BinnedSahBuilder(top_options).build(boxes, leaf_order);
  std::vector<Committed::Entry> ordered;
  ordered.reserve(leaf_order.size());
  for (const std::uint32_t index : leaf_order) ordered.push_back(next->entries[index]);
  next->entries = std::move(ordered);
  stats.top_level_ms = milliseconds_since(top_start);
  stats.top_level_nodes = next->top_level.size();
  next->triangles = stats.triangles;
  next->instanced_triangles = stats.instanced_triangles;

  // Nothing below throws but a rebuild the policy asks for, whose failure
  // keeps the refit.
  for (PendingRefit& pending : refits) {
    GeometrySlot& slot = *pending.slot;
    if (!slot.structure->refit(pending.mesh())) {
      auto rebuilt = std::shared_ptr<Accelerator>(make_accelerator(pending.mesh(), state.options.build));
      for (Committed::Entry& entry : next->entries)
        if (entry.mesh == slot.structure) entry.mesh = rebuilt;
      slot.structure = rebuilt;
      ++stats.rebuilds;
      continue;
    }
    ++stats.refits;
    const AccelStats after = slot.structure->stats();
    if (state.options.rebuild.mode == RebuildPolicy::Mode::refit_or_rebuild &&
        after.sah_cost > state.options.rebuild.max_sah_growth * after.sah_cost_at_build) {
      try {
        auto rebuilt = std::shared_ptr<Accelerator>(make_accelerator(pending.mesh(), state.options.build));
        for (Committed::Entry& entry : next->entries)
          if (entry.mesh == slot.structure) entry.mesh = rebuilt;
        slot.structure = rebuilt;
        ++stats.rebuilds;
      } catch (const std::bad_alloc&) {
        // The refitted structure is correct, only slower.
      }
    }
  }
  for (auto& [slot, structure] : built) slot->structure = structure;
  for (auto& [slot, level] : built_users) slot->user_level = level;
  for (GeometrySlot& slot : state.slots)
    if (slot.enabled) slot.moved = false;
  // Every enabled mesh's box, empty ones too (the top level leaves those out).
  for (const auto& [slot, bounds] : mesh_bounds) slot->committed_bounds = bounds;

  for (const Committed::Entry& entry : next->entries) {
    if (entry.kind == EntryKind::mesh) stats.bytes += entry.mesh->stats().total_bytes();
    if (entry.kind == EntryKind::user) stats.bytes += entry.user->bytes();
  }
  stats.bytes += next->top_level.size() * sizeof(bvh::Bvh2Node) + next->entries.size() * sizeof(Committed::Entry);
  stats.commit_ms = milliseconds_since(start);
  state.committed = std::move(next);
  state.stats = stats;
}

SceneStats Scene::stats() const { return state_->stats; }

AccelStats Scene::mesh_stats(GeometryId mesh) const {
  GeometrySlot& slot = state_->slot_of_kind(mesh, EntryKind::mesh, "mesh_stats");
  if (!slot.structure) throw SceneError("mesh_stats: mesh " + std::to_string(mesh) + " has not been committed");
  return slot.structure->stats();
}

Aabb Scene::bounds() const { return state_->committed ? state_->committed->bounds : Aabb{}; }

}  // namespace rtaccel
