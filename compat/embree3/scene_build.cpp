// Scene commit: gathers the enabled triangle and quad geometries into one
// TriangleMesh, builds a Bvh2 over it with the builder the build quality
// names, and puts the enabled instances in a second, top-level BVH.
#include <cstring>

#include <tbb/task_arena.h>

#include "errors.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/median_builder.hpp"
#include "rtaccel/bvh/refit.hpp"
#include "scene.hpp"

namespace rtaccel::embree3 {
namespace {

bool is_mesh(const Geometry& g) { return g.type == RTC_GEOMETRY_TYPE_TRIANGLE || g.type == RTC_GEOMETRY_TYPE_QUAD; }

Vec3f read_vertex(const BufferView& view, std::size_t i) {
  float xyz[3];
  std::memcpy(xyz, view.element(i), sizeof xyz);
  return {xyz[0], xyz[1], xyz[2]};
}

std::uint32_t read_index(const BufferView& view, std::size_t prim, int corner) {
  std::uint32_t index;
  std::memcpy(&index, view.element(prim) + 4 * corner, sizeof index);
  return index;
}

// Embree's quad split: (v0, v1, v3) and (v2, v3, v1).
constexpr int kQuadCorners[2][3] = {{0, 1, 3}, {2, 3, 1}};

bool has_mesh_buffers(const Geometry& g) {
  return g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0) && g.find_buffer(RTC_BUFFER_TYPE_VERTEX, 0);
}

Aabb triangle_bounds(const bvh::Bvh2& tree) {
  Aabb box;
  for (const TriangleVertices& t : tree.triangles) {
    box.extend(t.v0);
    box.extend(t.v1);
    box.extend(t.v2);
  }
  return box;
}

double node_area(const bvh::Bvh2& tree) {
  double area = 0;
  for (const bvh::Bvh2Node& node : tree.nodes) area += node.bounds().half_area();
  return area;
}

bvh::Bvh2 build_bvh(const TriangleMesh& mesh, RTCBuildQuality quality) {
  BuildOptions options;
  switch (quality) {
    case RTC_BUILD_QUALITY_LOW:
      return bvh::ObjectMedianBuilder(options).build(mesh);
    case RTC_BUILD_QUALITY_HIGH:
      options.sah_bins = 32;
      return bvh::BinnedSahBuilder(options).build(mesh);
    default:
      return bvh::BinnedSahBuilder(options).build(mesh);
  }
}

// The triangles and quads of every enabled mesh geometry, as one mesh, and
// which geometry primitive each triangle came from.
void gather_triangles(const Scene& scene, TriangleMesh& mesh, std::vector<TrianglePrim>& prims) {
  for (std::uint32_t id = 0; id < scene.geometries.size(); ++id) {
    const Geometry* g = scene.geometries[id].get();
    if (!g || !g->enabled || !is_mesh(*g) || !has_mesh_buffers(*g)) continue;
    const BufferView& index = *g->find_buffer(RTC_BUFFER_TYPE_INDEX, 0);
    const BufferView& vertex = *g->find_buffer(RTC_BUFFER_TYPE_VERTEX, 0);
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    for (std::size_t i = 0; i < vertex.count; ++i) mesh.positions.push_back(read_vertex(vertex, i));
    const bool quad = g->type == RTC_GEOMETRY_TYPE_QUAD;
    for (std::uint32_t p = 0; p < index.count; ++p) {
      for (std::uint32_t half = 0; half < (quad ? 2u : 1u); ++half) {
        std::array<std::uint32_t, 3> tri;
        for (int c = 0; c < 3; ++c) {
          const std::uint32_t i = read_index(index, p, quad ? kQuadCorners[half][c] : c);
          // Out of range stays out of range after the offset (validation drops it).
          tri[c] = i < vertex.count ? base + i : std::numeric_limits<std::uint32_t>::max();
        }
        mesh.indices.push_back(tri);
        prims.push_back({id, p, quad ? half + 1 : 0});
      }
    }
  }
}

std::shared_ptr<const TriangleLevel> build_triangles(const Scene& scene) {
  TriangleMesh mesh;
  std::vector<TrianglePrim> prims;
  gather_triangles(scene, mesh, prims);
  auto level = std::make_shared<TriangleLevel>();
  level->bvh = build_bvh(mesh, scene.quality);
  std::vector<bool> kept(prims.size(), false);
  level->leaf_prims.reserve(level->bvh.triangle_ids.size());
  for (std::uint32_t flat : level->bvh.triangle_ids) {
    level->leaf_prims.push_back(prims[flat]);
    kept[flat] = true;
  }
  for (std::size_t flat = 0; flat < prims.size(); ++flat)
    if (!kept[flat]) level->dropped.push_back(prims[flat]);
  level->built_node_area = node_area(level->bvh);
  level->bounds = triangle_bounds(level->bvh);
  return level;
}

// The same tree over the geometries' new vertex positions, by the core's
// refit (which keeps the node-box pad a fresh build has). Null when the
// triangles changed (another count, or a triangle that became valid or
// invalid) or the boxes grew too much: both take a rebuild.
std::shared_ptr<const TriangleLevel> refit_triangles(const Scene& scene, const TriangleLevel& old) {
  TriangleMesh mesh;
  std::vector<TrianglePrim> prims;
  gather_triangles(scene, mesh, prims);
  const std::size_t built_triangles = old.leaf_prims.size() + old.dropped.size();
  if (!bvh::holds_same_valid_triangles(mesh, built_triangles, old.bvh.triangle_ids.size(), [&](auto&& visit) {
        for (const std::uint32_t id : old.bvh.triangle_ids) visit(id);
      }))
    return nullptr;
  auto level = std::make_shared<TriangleLevel>(old);
  bvh::refit(level->bvh, mesh, scene.device->config.threads);
  if (node_area(level->bvh) > kRefitAreaGrowth * level->built_node_area) return nullptr;
  level->bounds = triangle_bounds(level->bvh);
  return level;
}

std::ptrdiff_t level_bytes(const TriangleLevel& level) {
  return static_cast<std::ptrdiff_t>(level.bvh.nodes.size() * sizeof(bvh::Bvh2Node) +
                                     level.bvh.triangles.size() * sizeof(TriangleVertices) +
                                     level.bvh.triangle_ids.size() * sizeof(std::uint32_t) +
                                     level.leaf_prims.size() * sizeof(TrianglePrim));
}

}  // namespace

SceneAccel::~SceneAccel() {
  try {
    device->memory_changed(-bytes);
  } catch (...) {
    // Freeing never fails.
  }
}

std::shared_ptr<const SceneAccel> build_scene_accel(Scene& scene, const SceneAccel* previous, TriangleUpdate update) {
  auto accel = std::make_shared<SceneAccel>(*scene.device);
  accel->context_filter = (scene.flags & RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION) != 0;

  if (previous && previous->triangles && update == TriangleUpdate::keep) accel->triangles = previous->triangles;
  if (previous && previous->triangles && update == TriangleUpdate::refit)
    accel->triangles = refit_triangles(scene, *previous->triangles);
  if (!accel->triangles) {
    scene.device->arena.execute([&] { accel->triangles = build_triangles(scene); });
  }
  accel->bounds.extend(accel->triangles->bounds);

  accel->geometries.resize(scene.geometries.size());
  std::vector<InstanceInfo> instances;
  std::vector<Aabb> instance_boxes;
  for (std::uint32_t id = 0; id < scene.geometries.size(); ++id) {
    const Geometry* g = scene.geometries[id].get();
    if (!g) continue;
    accel->geometries[id] = {g->mask, g->intersect_filter, g->occluded_filter, g->user_data};
    if (g->type != RTC_GEOMETRY_TYPE_INSTANCE || !g->enabled || !g->instanced_scene) continue;
    std::shared_ptr<const SceneAccel> child = g->instanced_scene->accel;
    if (!child) continue;  // never committed: nothing to hit
    const Aabb box = transform_box(g->local_to_world, child->bounds);
    instances.push_back({id, g->mask, inverse(g->local_to_world), std::move(child), box});
    instance_boxes.push_back(box);
  }
  std::vector<std::uint32_t> order;
  BuildOptions instance_options;
  instance_options.threads = 1;
  instance_options.sah_max_leaf_size = 1;  // an instance costs a whole scene's walk
  accel->instance_nodes = bvh::BinnedSahBuilder(instance_options).build(instance_boxes, order);
  for (std::uint32_t i : order) {
    accel->bounds.extend(instances[i].bounds);
    accel->instances.push_back(std::move(instances[i]));
  }

  const std::ptrdiff_t bytes = level_bytes(*accel->triangles) +
                               static_cast<std::ptrdiff_t>(accel->instance_nodes.size() * sizeof(bvh::Bvh2Node) +
                                                           accel->instances.size() * sizeof(InstanceInfo));
  scene.device->memory_changed(bytes);
  accel->bytes = bytes;
  return accel;
}

}  // namespace rtaccel::embree3
