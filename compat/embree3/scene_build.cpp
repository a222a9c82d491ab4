// Scene commit: gathers the enabled triangle and quad geometries into one
// TriangleMesh, builds a Bvh2 over it with the builder the build quality
// names, and puts the enabled instances in a second, top-level BVH.
#include <cstring>

#include <tbb/task_arena.h>

#include "box_bvh.hpp"
#include "errors.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/median_builder.hpp"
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

// The corners of one BVH triangle, read from the geometry's current buffers.
// Indices out of range give NaN corners, which no ray hits.
TriangleVertices prim_vertices(const Geometry& g, const TrianglePrim& prim) {
  const BufferView& index = *g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0);
  const BufferView& vertex = *g.find_buffer(RTC_BUFFER_TYPE_VERTEX, 0);
  Vec3f v[3];
  for (int c = 0; c < 3; ++c) {
    const int corner = prim.quad_half == 0 ? c : kQuadCorners[prim.quad_half - 1][c];
    const std::uint32_t i = read_index(index, prim.prim_id, corner);
    v[c] = i < vertex.count ? read_vertex(vertex, i) : Vec3f(std::numeric_limits<float>::quiet_NaN());
  }
  return {v[0], v[1], v[2]};
}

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

std::shared_ptr<const TriangleLevel> build_triangles(const Scene& scene) {
  TriangleMesh mesh;
  std::vector<TrianglePrim> prims;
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

const Geometry* mesh_geometry(const Scene& scene, const TrianglePrim& prim) {
  const Geometry* g = prim.geom_id < scene.geometries.size() ? scene.geometries[prim.geom_id].get() : nullptr;
  return g && has_mesh_buffers(*g) ? g : nullptr;
}

// The test of TriangleMesh::validate: finite corners, non-zero cross product.
bool is_valid_triangle(const TriangleVertices& v) {
  return is_finite(v.v0) && is_finite(v.v1) && is_finite(v.v2) && !(cross(v.v1 - v.v0, v.v2 - v.v0) == Vec3f(0.0f));
}

// New corners for the same triangles, then the boxes bottom up (children
// follow their parent in the node array). Null when the set of valid
// triangles changed (a kept one is no longer finite, a dropped one became
// valid): that takes a rebuild.
std::shared_ptr<const TriangleLevel> refit_triangles(const Scene& scene, const TriangleLevel& old) {
  for (const TrianglePrim& prim : old.dropped) {
    const Geometry* g = mesh_geometry(scene, prim);
    if (g && is_valid_triangle(prim_vertices(*g, prim))) return nullptr;
  }
  auto level = std::make_shared<TriangleLevel>(old);
  bvh::Bvh2& tree = level->bvh;
  for (std::size_t i = 0; i < tree.triangles.size(); ++i) {
    const TrianglePrim& prim = level->leaf_prims[i];
    const Geometry* g = mesh_geometry(scene, prim);
    if (!g) return nullptr;
    const TriangleVertices v = prim_vertices(*g, prim);
    if (!is_finite(v.v0) || !is_finite(v.v1) || !is_finite(v.v2)) return nullptr;
    tree.triangles[i] = v;
  }
  for (std::size_t n = tree.nodes.size(); n-- > 0;) {
    bvh::Bvh2Node& node = tree.nodes[n];
    Aabb box;
    if (node.is_leaf()) {
      for (std::uint32_t i = node.first_index; i < node.first_index + node.triangle_count; ++i) {
        box.extend(tree.triangles[i].v0);
        box.extend(tree.triangles[i].v1);
        box.extend(tree.triangles[i].v2);
      }
    } else {
      box.extend(tree.nodes[node.first_index].bounds());
      box.extend(tree.nodes[node.first_index + 1].bounds());
    }
    node.bounds_min = box.min;
    node.bounds_max = box.max;
  }
  if (node_area(tree) > kRefitAreaGrowth * level->built_node_area) return nullptr;
  level->bounds = triangle_bounds(tree);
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
  accel->instance_nodes = build_box_bvh(instance_boxes, order);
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
