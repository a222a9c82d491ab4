// rtcPointQuery, rtcPointQuery4/8/16 and rtcSetGeometryPointQueryFunction
// (point_query.hpp has the contract): a nearest-first walk of the commit's
// point-query index, the callbacks at its leaves, and instances entered with
// their transforms pushed onto the caller's context.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "errors.hpp"
#include "point_query.hpp"
#include "rtaccel/affine.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "scene.hpp"
#include "traverse_scene.hpp"

namespace rtaccel::embree3 {

std::size_t PointQueryGeometry::primitive_count() const {
  if (type == RTC_GEOMETRY_TYPE_USER) return user_primitive_count;
  if (type == RTC_GEOMETRY_TYPE_INSTANCE) return 1;
  return index.count;
}

bool make_point_query_geometry(const Geometry& g, unsigned embree_id, PointQueryGeometry& out) {
  out = {};
  out.embree_id = embree_id;
  out.type = g.type;
  out.callback = g.point_query_function;
  switch (g.type) {
    case RTC_GEOMETRY_TYPE_TRIANGLE:
    case RTC_GEOMETRY_TYPE_QUAD: {
      const BufferView* index = g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0);
      const BufferView* vertex = g.find_buffer(RTC_BUFFER_TYPE_VERTEX, 0);
      if (!index || !vertex) return false;
      out.index = *index;
      out.vertex = *vertex;
      return true;
    }
    case RTC_GEOMETRY_TYPE_USER:
      if (g.user_primitive_count == 0 || !g.bounds_function) return false;
      out.user_primitive_count = g.user_primitive_count;
      out.bounds = g.bounds_function;
      out.bounds_user_data = g.bounds_user_data;
      return true;
    case RTC_GEOMETRY_TYPE_INSTANCE: {
      if (!instanceable(g)) return false;
      out.local_to_world = to_core_transform(g.local_to_world);
      if (affine::transform_problem(out.local_to_world)) return false;
      out.world_to_local = affine::inverse(out.local_to_world);
      out.instanced = g.instanced_scene->accel;
      return true;
    }
    default:
      return false;
  }
}

namespace {

Vec3f read_vertex(const BufferView& view, std::uint32_t i) {
  float xyz[3];
  std::memcpy(xyz, view.element(i), sizeof xyz);
  return {xyz[0], xyz[1], xyz[2]};
}

// The primitive's box; empty where it has none (an index out of range), which
// the builder leaves out like a non-finite one.
Aabb primitive_box(const PointQueryGeometry& g, std::uint32_t primitive) {
  Aabb box;
  switch (g.type) {
    case RTC_GEOMETRY_TYPE_TRIANGLE:
    case RTC_GEOMETRY_TYPE_QUAD: {
      const int corners = g.type == RTC_GEOMETRY_TYPE_QUAD ? 4 : 3;
      for (int c = 0; c < corners; ++c) {
        const std::uint32_t vertex = read_index(g.index, primitive, c);
        if (vertex >= g.vertex.count) return {};
        box.extend(read_vertex(g.vertex, vertex));
      }
      return box;
    }
    case RTC_GEOMETRY_TYPE_USER: {
      RTCBounds bounds{};
      const RTCBoundsFunctionArguments args{g.bounds_user_data, primitive, 0, &bounds};
      g.bounds(&args);
      return {{bounds.lower_x, bounds.lower_y, bounds.lower_z}, {bounds.upper_x, bounds.upper_y, bounds.upper_z}};
    }
    case RTC_GEOMETRY_TYPE_INSTANCE:
      return affine::world_bounds(g.local_to_world, g.instanced->bounds);
    default:
      return {};
  }
}

}  // namespace

const PointQueryIndex& PointQueries::index(unsigned threads) const {
  std::call_once(built_, [&] {
    auto index = std::make_unique<PointQueryIndex>();
    std::vector<Aabb> boxes;
    std::vector<PointQueryIndex::Entry> entries;
    for (std::uint32_t geometry = 0; geometry < geometries.size(); ++geometry) {
      const PointQueryGeometry& g = geometries[geometry];
      for (std::uint32_t primitive = 0; primitive < g.primitive_count(); ++primitive) {
        boxes.push_back(primitive_box(g, primitive));
        entries.push_back({geometry, primitive});
      }
    }
    BuildOptions options;
    options.threads = threads;
    std::vector<std::uint32_t> leaf_order;
    index->nodes = bvh::BinnedSahBuilder(options).build(boxes, leaf_order);
    index->entries.reserve(leaf_order.size());
    for (const std::uint32_t box : leaf_order) index->entries.push_back(entries[box]);
    index_ = std::move(index);
  });
  return *index_;
}

namespace {

// Affine maps as Embree's context stores them: 4x4, column major.
void store_column_major(const Transform3x4& t, float out[16]) {
  for (int column = 0; column < 4; ++column) {
    for (int row = 0; row < 3; ++row) out[4 * column + row] = t.m[4 * row + column];
    out[4 * column + 3] = column == 3 ? 1.0f : 0.0f;
  }
}
Transform3x4 load_column_major(const float in[16]) {
  Transform3x4 t;
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 4; ++column) t.m[4 * row + column] = in[4 * column + row];
  return t;
}
// a after b: x -> a(b(x)).
Transform3x4 compose(const Transform3x4& a, const Transform3x4& b) {
  Transform3x4 c;
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 4; ++column) {
      double sum = column == 3 ? a.m[4 * row + 3] : 0.0;
      for (int k = 0; k < 3; ++k) sum += double(a.m[4 * row + k]) * b.m[4 * k + column];
      c.m[4 * row + column] = static_cast<float>(sum);
    }
  return c;
}

// The query domain in the space of the scene being walked.
struct QueryDomain {
  Vec3f center;
  // The world-to-here map's scale where it is a similarity (dist(Mx, My) =
  // scale * dist(x, y)), 0 where it is not; 1 in world space.
  float similarity_scale = 1.0f;
  Vec3f row_lengths{1, 1, 1};  // of the linear part: the ellipsoid's box per unit radius
  bool empty = false;          // a negative or NaN radius meets nothing
  float radius = 0;            // world radius scaled into this space (similarity)
  Vec3f half_extent{};         // the ellipsoid's box (otherwise)

  void set_radius(float world_radius) {
    empty = !(world_radius >= 0);
    if (similarity_scale > 0) radius = world_radius * similarity_scale;
    else half_extent = row_lengths * world_radius;
  }
  bool meets(const bvh::Bvh2Node& node, float& distance_squared) const {
    if (empty) return false;
    if (similarity_scale > 0) {
      distance_squared = 0;
      for (int axis = 0; axis < 3; ++axis) {
        const float below = node.bounds_min[axis] - center[axis], above = center[axis] - node.bounds_max[axis];
        const float gap = std::max({below, above, 0.0f});
        distance_squared += gap * gap;
      }
      return distance_squared <= radius * radius;
    }
    distance_squared = 0;  // boxes: no order among those that overlap
    for (int axis = 0; axis < 3; ++axis)
      if (!(node.bounds_min[axis] <= center[axis] + half_extent[axis] &&
            center[axis] - half_extent[axis] <= node.bounds_max[axis]))
        return false;
    return true;
  }
};

QueryDomain domain_of(const RTCPointQuery& query, const RTCPointQueryContext& context) {
  QueryDomain domain;
  const Vec3f point{query.x, query.y, query.z};
  if (context.instStackSize == 0) {
    domain.center = point;
  } else {
    const Transform3x4 world_to_here = load_column_major(context.world2inst[context.instStackSize - 1]);
    domain.center = world_to_here.point(point);
    // A similarity's linear part has orthogonal columns of one length, the
    // scale; the tolerance is relative to it (Embree's is absolute, 1e-5).
    double column[3][3], row_squared[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) {
        column[c][r] = world_to_here.m[4 * r + c];
        row_squared[r] += column[c][r] * column[c][r];
      }
    const auto dot = [&](int a, int b) {
      return column[a][0] * column[b][0] + column[a][1] * column[b][1] + column[a][2] * column[b][2];
    };
    const double length_squared = dot(0, 0), tolerance = 1e-5 * length_squared;
    const bool similarity = length_squared > 0 && std::fabs(dot(1, 1) - length_squared) <= tolerance &&
                            std::fabs(dot(2, 2) - length_squared) <= tolerance &&
                            std::fabs(dot(0, 1)) <= tolerance && std::fabs(dot(0, 2)) <= tolerance &&
                            std::fabs(dot(1, 2)) <= tolerance;
    domain.similarity_scale = similarity ? static_cast<float>(std::sqrt(length_squared)) : 0.0f;
    domain.row_lengths = {static_cast<float>(std::sqrt(row_squared[0])), static_cast<float>(std::sqrt(row_squared[1])),
                          static_cast<float>(std::sqrt(row_squared[2]))};
  }
  domain.set_radius(query.radius);
  return domain;
}

struct PointQueryCall {
  RTCPointQuery* query;
  RTCPointQueryContext* context;
  RTCPointQueryFunction function;  // the query's own callback, may be null
  void* user;
};

bool walk(const SceneAccel& accel, const PointQueryCall& call);

// The callbacks for one primitive, or the walk into an instance. Returns
// whether a callback shrank the radius.
bool visit(const PointQueryGeometry& g, std::uint32_t primitive, const QueryDomain& domain,
           const PointQueryCall& call) {
  RTCPointQueryContext& context = *call.context;
  if (g.type == RTC_GEOMETRY_TYPE_INSTANCE) {
    const unsigned level = context.instStackSize;
    if (level >= RTC_MAX_INSTANCE_LEVEL_COUNT) return false;  // deeper than Embree's stack
    Transform3x4 world_to_local = g.world_to_local, local_to_world = g.local_to_world;
    if (level > 0) {
      world_to_local = compose(world_to_local, load_column_major(context.world2inst[level - 1]));
      local_to_world = compose(load_column_major(context.inst2world[level - 1]), local_to_world);
    }
    store_column_major(world_to_local, context.world2inst[level]);
    store_column_major(local_to_world, context.inst2world[level]);
    context.instID[level] = g.embree_id;
    context.instStackSize = level + 1;
    const bool changed = walk(*g.instanced, call);
    context.instStackSize = level;
    context.instID[level] = RTC_INVALID_GEOMETRY_ID;
    return changed;
  }
  RTCPointQueryFunctionArguments args{call.query, call.user,    primitive, g.embree_id,
                                      call.context, domain.similarity_scale};
  bool changed = false;
  if (call.function) changed = call.function(&args);
  if (g.callback) changed = g.callback(&args) || changed;
  return changed;
}

bool walk(const SceneAccel& accel, const PointQueryCall& call) {
  const PointQueryIndex& index = accel.point_queries.index(accel.device->config.threads);
  if (index.nodes.empty()) return false;
  QueryDomain domain = domain_of(*call.query, *call.context);
  float root_distance;
  if (!domain.meets(index.nodes[0], root_distance)) return false;
  bool changed = false;
  // Depth-first, the nearer child first; a node is tested again when it is
  // popped, since a callback may have shrunk the radius since it was pushed.
  // Each level adds at most one entry; trees are at most 64 levels deep.
  std::uint32_t stack[2 * 64 + 2];
  unsigned size = 0;
  stack[size++] = 0;
  while (size > 0) {
    const bvh::Bvh2Node& node = index.nodes[stack[--size]];
    float distance;
    if (!domain.meets(node, distance)) continue;
    if (node.is_leaf()) {
      for (std::uint32_t i = 0; i < node.triangle_count; ++i) {
        const PointQueryIndex::Entry entry = index.entries[node.first_index + i];
        if (visit(accel.point_queries.geometries[entry.geometry], entry.primitive, domain, call)) {
          changed = true;
          domain.set_radius(call.query->radius);
        }
      }
      continue;
    }
    std::uint32_t near = node.first_index, far = node.first_index + 1;
    float near_distance, far_distance;
    const bool near_meets = domain.meets(index.nodes[near], near_distance);
    const bool far_meets = domain.meets(index.nodes[far], far_distance);
    if (near_meets && far_meets) {
      if (far_distance < near_distance) std::swap(near, far);
      stack[size++] = far;  // below the nearer one, which is popped next
      stack[size++] = near;
    } else if (near_meets || far_meets) {
      stack[size++] = near_meets ? near : far;
    }
  }
  return changed;
}

template <unsigned N, class Packet>
bool point_query_packet(const int* valid, RTCScene handle, Packet* queries, RTCPointQueryContext* context,
                        RTCPointQueryFunction function, void** user) {
  Scene* scene = from_handle(handle);
  try {
    require(scene, "scene");
    require_pointer(valid, "valid mask");
    require_pointer(queries, "point query");
    require_pointer(context, "point query context");
    const SceneAccel& accel = committed_accel(*scene);
    bool changed = false;
    for (unsigned i = 0; i < N; ++i) {
      if (valid[i] == 0) continue;
      RTCPointQuery query{queries->x[i], queries->y[i], queries->z[i], queries->time[i], queries->radius[i]};
      changed = walk(accel, {&query, context, function, user ? user[i] : nullptr}) || changed;
      queries->radius[i] = query.radius;
    }
    return changed;
  } catch (...) {
    report_current_exception(scene ? scene->device.get() : nullptr);
    return false;
  }
}

}  // namespace

}  // namespace rtaccel::embree3

using namespace rtaccel::embree3;

RTC_API void rtcSetGeometryPointQueryFunction(RTCGeometry handle, RTCPointQueryFunction function) {
  with_geometry(handle, [function](Geometry& g) { g.point_query_function = function; });
}

RTC_API bool rtcPointQuery(RTCScene handle, struct RTCPointQuery* query, struct RTCPointQueryContext* context,
                           RTCPointQueryFunction function, void* user) {
  Scene* scene = from_handle(handle);
  try {
    require(scene, "scene");
    require_pointer(query, "point query");
    require_pointer(context, "point query context");
    if (context->instStackSize > RTC_MAX_INSTANCE_LEVEL_COUNT)
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcPointQuery: context instStackSize exceeds RTC_MAX_INSTANCE_LEVEL_COUNT");
    return walk(committed_accel(*scene), {query, context, function, user});
  } catch (...) {
    report_current_exception(scene ? scene->device.get() : nullptr);
    return false;
  }
}

RTC_API bool rtcPointQuery4(const int* valid, RTCScene scene, struct RTCPointQuery4* query,
                            struct RTCPointQueryContext* context, RTCPointQueryFunction function, void** user) {
  return point_query_packet<4>(valid, scene, query, context, function, user);
}
RTC_API bool rtcPointQuery8(const int* valid, RTCScene scene, struct RTCPointQuery8* query,
                            struct RTCPointQueryContext* context, RTCPointQueryFunction function, void** user) {
  return point_query_packet<8>(valid, scene, query, context, function, user);
}
RTC_API bool rtcPointQuery16(const int* valid, RTCScene scene, struct RTCPointQuery16* query,
                             struct RTCPointQueryContext* context, RTCPointQueryFunction function, void** user) {
  return point_query_packet<16>(valid, scene, query, context, function, user);
}
