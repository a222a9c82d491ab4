// Point queries (rtcPointQuery) through the Embree 3 API, answers printed as
// text for run_probe.sh to compare between real Embree and our libembree3.
//
// The callbacks compute closest points themselves, in world space from this
// program's own copies of the geometry and the instance transforms, and
// break ties by (instance, geometry, primitive): so the answers do not depend
// on the order in which a library visits primitives, only on which it
// visits. That covers triangles, quads, a user geometry, a query callback
// beside geometry callbacks, Embree instances under a rigid motion, a uniform
// scale and a non-uniform scale (similarityScale as each library reports it),
// instancing by the application (a callback that pushes a transform onto the
// context and calls rtcPointQuery again), a finite radius, and the check that
// every primitive within the radius got a callback.
#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

namespace {

using Vec = std::array<float, 3>;
Vec operator-(Vec a, Vec b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec operator+(Vec a, Vec b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec operator*(float s, Vec a) { return {s * a[0], s * a[1], s * a[2]}; }
float dot(Vec a, Vec b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
float length(Vec a) { return std::sqrt(dot(a, a)); }

// The closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec closest_on_triangle(Vec p, Vec a, Vec b, Vec c) {
  const Vec ab = b - a, ac = c - a, ap = p - a;
  const float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec bp = p - b;
  const float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec cp = p - c;
  const float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const float denom = 1 / (va + vb + vc);
  return a + (vb * denom) * ab + (vc * denom) * ac;
}

// Row-major 3x4 object-to-world maps.
using Affine = std::array<float, 12>;
constexpr Affine kIdentity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
Vec apply(const Affine& m, Vec p) {
  return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3], m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
          m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]};
}

RTCDevice device;

// The object scene's geometry, as this program knows it.
struct Mesh {
  std::vector<Vec> vertices;
  std::vector<std::array<unsigned, 4>> primitives;  // triangles use the first three
  bool quads = false;
};
std::vector<Mesh> meshes;                     // by geometry id 0 and 1
const Vec kBallCentres[2] = {{2.5f, 0, 0}, {2.5f, 1.5f, 0}};  // geometry 2: balls of radius 0.25
constexpr float kBallRadius = 0.25f;

// Instances: id -> object-to-world map (the top scene's and the application's).
Affine instance_maps[8];

struct Closest {
  float distance = INFINITY;
  Vec point{};
  unsigned inst = RTC_INVALID_GEOMETRY_ID, geom = RTC_INVALID_GEOMETRY_ID, prim = RTC_INVALID_GEOMETRY_ID;
  float similarity = -1;  // as the callback that found it saw it
  unsigned stack_size = 0;

  // Whether the candidate at distance d, within `radius`, replaces this one.
  bool improved_by(float d, float radius, unsigned i, unsigned g, unsigned p) const {
    if (!(d <= radius) || d > distance) return false;
    return d < distance || std::make_tuple(i, g, p) < std::make_tuple(inst, geom, prim);
  }
};

// The candidate's closest point in world space.
Vec world_closest(unsigned inst, unsigned geom, unsigned prim, Vec query) {
  const Affine& m = inst == RTC_INVALID_GEOMETRY_ID ? kIdentity : instance_maps[inst];
  if (geom == 2) {
    // A ball under an affine map is not a ball; the probe only places balls
    // under rigid motions and uniform scales, where it is.
    const Vec centre = apply(m, kBallCentres[prim]);
    const float scale = length(apply(m, {1, 0, 0}) - apply(m, {0, 0, 0}));
    const Vec to = query - centre;
    const float d = length(to);
    return d == 0 ? centre : centre + (scale * kBallRadius / d) * to;
  }
  const Mesh& mesh = meshes[geom];
  const auto& p = mesh.primitives[prim];
  const Vec a = apply(m, mesh.vertices[p[0]]), b = apply(m, mesh.vertices[p[1]]), c = apply(m, mesh.vertices[p[2]]);
  Vec best = closest_on_triangle(query, a, b, c);
  if (mesh.quads) {
    const Vec d = apply(m, mesh.vertices[p[3]]);
    const Vec other = closest_on_triangle(query, a, c, d);
    if (length(other - query) < length(best - query)) best = other;
  }
  return best;
}

bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
  auto* result = static_cast<Closest*>(args->userPtr);
  const unsigned inst = args->context->instStackSize > 0 ? args->context->instID[0] : RTC_INVALID_GEOMETRY_ID;
  const Vec query{args->query->x, args->query->y, args->query->z};
  const Vec point = world_closest(inst, args->geomID, args->primID, query);
  const float d = length(point - query);
  if (!result->improved_by(d, args->query->radius, inst, args->geomID, args->primID)) return false;
  *result = {d, point, inst, args->geomID, args->primID, args->similarityScale, args->context->instStackSize};
  if (d == args->query->radius) return false;
  args->query->radius = d;
  return true;
}

// What a scene holds: per instance (RTC_INVALID_GEOMETRY_ID: none) the
// object scene's geometry ids it places.
struct Placement {
  unsigned inst;
  std::vector<unsigned> geoms;
};

// The same answer by trying every primitive.
Closest brute_force(const std::vector<Placement>& placements, Vec query, float radius) {
  Closest best;
  for (const Placement& placement : placements)
    for (const unsigned geom : placement.geoms) {
      const std::size_t count = geom == 2 ? 2 : meshes[geom].primitives.size();
      for (unsigned prim = 0; prim < count; ++prim) {
        const Vec point = world_closest(placement.inst, geom, prim, query);
        const float d = length(point - query);
        if (best.improved_by(d, radius, placement.inst, geom, prim)) best = {d, point, placement.inst, geom, prim};
      }
    }
  return best;
}

// Instancing by the application: a user geometry of one primitive whose
// callback pushes the instance onto the context and queries the object scene.
struct AppInstance {
  RTCScene object;
  unsigned id;
  Affine object_to_world, world_to_object;
};

void app_instance_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* instance = static_cast<const AppInstance*>(args->geometryUserPtr);
  RTCBounds object;
  rtcGetSceneBounds(instance->object, &object);
  Vec lower{INFINITY, INFINITY, INFINITY}, upper{-INFINITY, -INFINITY, -INFINITY};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec p = apply(instance->object_to_world, {corner & 1 ? object.upper_x : object.lower_x,
                                                    corner & 2 ? object.upper_y : object.lower_y,
                                                    corner & 4 ? object.upper_z : object.lower_z});
    for (int a = 0; a < 3; ++a) lower[a] = std::min(lower[a], p[a]), upper[a] = std::max(upper[a], p[a]);
  }
  *args->bounds_o = RTCBounds{lower[0], lower[1], lower[2], 0, upper[0], upper[1], upper[2], 0};
}

void store_column_major(const Affine& m, float out[16]) {
  for (int column = 0; column < 4; ++column) {
    for (int row = 0; row < 3; ++row) out[4 * column + row] = m[4 * row + column];
    out[4 * column + 3] = column == 3 ? 1.0f : 0.0f;
  }
}

AppInstance* app_instances[2];
bool app_instance_callback(RTCPointQueryFunctionArguments* args) {
  const AppInstance& instance = *app_instances[args->geomID];
  RTCPointQueryContext* context = args->context;
  store_column_major(instance.world_to_object, context->world2inst[0]);
  store_column_major(instance.object_to_world, context->inst2world[0]);
  context->instID[0] = instance.id;
  context->instStackSize = 1;
  const float radius = args->query->radius;
  rtcPointQuery(instance.object, args->query, context, nullptr, args->userPtr);
  context->instStackSize = 0;
  context->instID[0] = RTC_INVALID_GEOMETRY_ID;
  return args->query->radius < radius;
}

Mesh ball_mesh(Vec centre, float radius, int rings) {
  Mesh mesh;
  const int segments = 2 * rings;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const float phi = 3.14159265f * float(r) / float(rings), theta = 6.2831853f * float(s) / float(segments);
      mesh.vertices.push_back({centre[0] + radius * std::sin(phi) * std::cos(theta), centre[1] + radius * std::cos(phi),
                               centre[2] + radius * std::sin(phi) * std::sin(theta)});
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const unsigned a = r * segments + s, b = r * segments + (s + 1) % segments, c = a + segments, d = b + segments;
      mesh.primitives.push_back({a, c, b, 0});
      mesh.primitives.push_back({b, c, d, 0});
    }
  return mesh;
}

void attach_mesh(RTCScene scene, const Mesh& mesh) {
  RTCGeometry g = rtcNewGeometry(device, mesh.quads ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) v[3 * i + c] = mesh.vertices[i][c];
  const unsigned corners = mesh.quads ? 4 : 3;
  auto* index = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, mesh.quads ? RTC_FORMAT_UINT4 : RTC_FORMAT_UINT3, 4 * corners, mesh.primitives.size()));
  for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
    for (unsigned c = 0; c < corners; ++c) index[corners * p + c] = mesh.primitives[p][c];
  rtcSetGeometryPointQueryFunction(g, closest_point_callback);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
}

void ball_bounds(const RTCBoundsFunctionArguments* args) {
  const Vec& c = kBallCentres[args->primID];
  *args->bounds_o = RTCBounds{c[0] - kBallRadius, c[1] - kBallRadius, c[2] - kBallRadius, 0,
                              c[0] + kBallRadius, c[1] + kBallRadius, c[2] + kBallRadius, 0};
}
void no_intersect(const RTCIntersectFunctionNArguments*) {}

void query(const char* label, RTCScene scene, const std::vector<Placement>& placements, Vec point, float radius,
           bool query_callback) {
  RTCPointQuery q{};
  q.x = point[0], q.y = point[1], q.z = point[2], q.radius = radius, q.time = 0;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  Closest result;
  const bool changed = rtcPointQuery(scene, &q, &context, query_callback ? closest_point_callback : nullptr, &result);
  const Closest expected = brute_force(placements, point, radius);
  const bool agrees = expected.geom == result.geom && expected.prim == result.prim && expected.inst == result.inst &&
                      expected.distance == result.distance;
  if (result.geom == RTC_INVALID_GEOMETRY_ID) {
    std::printf("%-14s (%6.2f %6.2f %6.2f) r %-5g: nothing, changed %d, brute force agrees %d\n", label, point[0],
                point[1], point[2], radius, changed, agrees);
    return;
  }
  std::printf("%-14s (%6.2f %6.2f %6.2f) r %-5g: d %.4f at (%.4f %.4f %.4f) inst %d geom %u prim %u scale %.3f "
              "stack %u changed %d radius %.4f, brute force agrees %d\n",
              label, point[0], point[1], point[2], radius, result.distance, result.point[0], result.point[1],
              result.point[2], int(result.inst), result.geom, result.prim, result.similarity, result.stack_size,
              changed, q.radius, agrees);
}

}  // namespace

int main() {
  device = rtcNewDevice("threads=1");
  meshes.push_back(ball_mesh({0, 0, 0}, 1.0f, 8));
  Mesh quads;
  quads.quads = true;
  quads.vertices = {{-1, -1, 3}, {1, -1, 3}, {1, 1, 3}, {-1, 1, 3}, {-1, -1, 4}, {1, -1, 4}, {1, 1, 4}, {-1, 1, 4}};
  quads.primitives = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1}};
  meshes.push_back(quads);

  RTCScene object = rtcNewScene(device);
  attach_mesh(object, meshes[0]);
  attach_mesh(object, meshes[1]);
  RTCGeometry balls = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(balls, 2);
  rtcSetGeometryBoundsFunction(balls, ball_bounds, nullptr);
  rtcSetGeometryIntersectFunction(balls, no_intersect);
  rtcSetGeometryPointQueryFunction(balls, closest_point_callback);
  rtcCommitGeometry(balls);
  rtcAttachGeometry(object, balls);
  rtcReleaseGeometry(balls);
  rtcCommitScene(object);

  const Vec points[] = {{0, 0, 0},    {0.3f, 0.2f, -0.1f}, {0, 0, 2.2f}, {0.4f, -0.3f, 3.5f}, {2.5f, 0.7f, 0.1f},
                        {3.5f, 0, 0}, {-4, 2, 1},          {1, 1, 1},    {0.1f, 0.2f, 6.0f},  {2.4f, 3, -1}};
  std::printf("error %d\n", int(rtcGetDeviceError(device)));
  const unsigned none = RTC_INVALID_GEOMETRY_ID;
  const std::vector<Placement> in_object{{none, {0, 1, 2}}};
  for (const Vec& p : points) query("object", object, in_object, p, INFINITY, false);
  for (const Vec& p : points) query("object r0.6", object, in_object, p, 0.6f, false);
  for (const Vec& p : points) query("object +query", object, in_object, p, INFINITY, true);

  // Embree instances of the object scene.
  const float c = std::cos(0.5f), s = std::sin(0.5f);
  instance_maps[0] = {c, -s, 0, 5, s, c, 0, -1, 0, 0, 1, 2};      // rotation about z and a shift
  instance_maps[1] = {2, 0, 0, -6, 0, 2, 0, 0, 0, 0, 2, 0};       // uniform scale
  instance_maps[2] = {1, 0, 0, 0, 0, 1.5f, 0, 8, 0, 0, 0.5f, 0};  // non-uniform scale (no user balls here)
  RTCScene object_meshes = rtcNewScene(device);
  attach_mesh(object_meshes, meshes[0]);
  attach_mesh(object_meshes, meshes[1]);
  rtcCommitScene(object_meshes);
  RTCScene top = rtcNewScene(device);
  for (unsigned id = 0; id < 3; ++id) {
    RTCGeometry instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, id == 2 ? object_meshes : object);
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, instance_maps[id].data());
    rtcCommitGeometry(instance);
    rtcAttachGeometryByID(top, instance, id);
    rtcReleaseGeometry(instance);
  }
  rtcCommitScene(top);
  const Vec world_points[] = {{5, -1, 2},  {5.8f, -0.2f, 2}, {5, -1, 5.5f}, {-6, 0, 0}, {-3.5f, 0.5f, 0.5f},
                              {-6, 0, 7},  {0, 8, 0},        {0.2f, 9.9f, 0.1f}, {0, 8, 3}, {1, 4, 1},
                              {10, 10, 10}};
  const std::vector<Placement> in_top{{0, {0, 1, 2}}, {1, {0, 1, 2}}, {2, {0, 1}}};
  for (const Vec& p : world_points) query("instances", top, in_top, p, INFINITY, false);
  for (const Vec& p : world_points) query("instances r1", top, in_top, p, 1.0f, false);

  // Instancing by the application, under the first two maps.
  RTCScene app = rtcNewScene(device);
  for (unsigned id = 0; id < 2; ++id) {
    static AppInstance storage[2];
    const Affine& m = instance_maps[id];
    // Inverses of a rotation-and-shift and of a uniform scale, in closed form.
    const Affine inverse = id == 0 ? Affine{c, s, 0, -(c * m[3] + s * m[7]), -s, c, 0, -(-s * m[3] + c * m[7]), 0, 0, 1, -m[11]}
                                   : Affine{0.5f, 0, 0, 3, 0, 0.5f, 0, 0, 0, 0, 0.5f, 0};
    storage[id] = {object, id, m, inverse};
    app_instances[id] = &storage[id];
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, 1);
    rtcSetGeometryUserData(g, &storage[id]);
    rtcSetGeometryBoundsFunction(g, app_instance_bounds, &storage[id]);
    rtcSetGeometryIntersectFunction(g, no_intersect);
    rtcSetGeometryPointQueryFunction(g, app_instance_callback);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(app, g, id);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(app);
  const std::vector<Placement> in_app{{0, {0, 1, 2}}, {1, {0, 1, 2}}};
  for (const Vec& p : world_points) query("app instances", app, in_app, p, INFINITY, false);

  std::printf("error %d\n", int(rtcGetDeviceError(device)));
  rtcReleaseScene(app);
  rtcReleaseScene(top);
  rtcReleaseScene(object_meshes);
  rtcReleaseScene(object);
  rtcReleaseDevice(device);
  return 0;
}
