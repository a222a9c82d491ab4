// Scenes built through the Embree 3 API and the answers printed as text, so
// that real Embree's answers and our libembree3's can be compared line for
// line (run_probe.sh runs this program on both). What it covers is what the
// tutorials and embree_verify reach least: masks inside one scene's static
// geometry (which our library merges into one structure), filters that
// reject, quads (u, v and Ng), instances of a merged scene (instID), user
// geometry with a filter, a moved mesh after a refit commit, and disabled
// geometry. Rays aim at triangle interiors, away from edges, and the numbers
// are printed rounded, so both libraries' rounding gives the same text.
#include <embree3/rtcore.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace {

RTCDevice device;

// A square in the plane z = z0 over [x0, x0 + 1] x [0, 1], as two triangles or one quad.
RTCGeometry square(float x0, float z0, bool quad, unsigned mask) {
  RTCGeometry g = rtcNewGeometry(device, quad ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, 4));
  const float corners[4][3] = {{x0, 0, z0}, {x0 + 1, 0, z0}, {x0 + 1, 1, z0}, {x0, 1, z0}};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) v[3 * i + c] = corners[i][c];
  if (quad) {
    auto* q = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 16, 1));
    q[0] = 0, q[1] = 1, q[2] = 2, q[3] = 3;
  } else {
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, 2));
    t[0] = 0, t[1] = 1, t[2] = 2, t[3] = 0, t[4] = 2, t[5] = 3;
  }
  rtcSetGeometryMask(g, mask);
  return g;
}

// Rejects every hit on primitive 1 (the upper-left triangle of a square).
void reject_prim_one(const RTCFilterFunctionNArguments* args) {
  if (RTCHitN_primID(args->hit, args->N, 0) == 1) args->valid[0] = 0;
}

// A user geometry of one sphere of radius 0.25 at (cx, 0.5, 0).
struct Sphere {
  float cx;
  unsigned geom_id;
};

void sphere_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* s = static_cast<const Sphere*>(args->geometryUserPtr);
  *args->bounds_o = RTCBounds{s->cx - 0.25f, 0.25f, -0.25f, 0, s->cx + 0.25f, 0.75f, 0.25f, 0};
}

void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  const auto* s = static_cast<const Sphere*>(args->geometryUserPtr);
  RTCRayHit* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
  const float ox = rh->ray.org_x - s->cx, oy = rh->ray.org_y - 0.5f, oz = rh->ray.org_z;
  const float dx = rh->ray.dir_x, dy = rh->ray.dir_y, dz = rh->ray.dir_z;
  const float a = dx * dx + dy * dy + dz * dz, b = 2 * (ox * dx + oy * dy + oz * dz);
  const float c = ox * ox + oy * oy + oz * oz - 0.0625f;
  const float disc = b * b - 4 * a * c;
  if (disc < 0) return;
  const float t = (-b - std::sqrt(disc)) / (2 * a);
  if (!(t > rh->ray.tnear && t < rh->ray.tfar)) return;
  RTCHit candidate{};
  candidate.Ng_x = ox + t * dx, candidate.Ng_y = oy + t * dy, candidate.Ng_z = oz + t * dz;
  candidate.primID = args->primID;
  candidate.geomID = args->geomID;
  candidate.instID[0] = args->context->instID[0];
  int valid = -1;
  const RTCFilterFunctionNArguments filter{&valid, args->geometryUserPtr, args->context,
                                           reinterpret_cast<RTCRayN*>(&rh->ray),
                                           reinterpret_cast<RTCHitN*>(&candidate), 1};
  const float old_tfar = rh->ray.tfar;
  rh->ray.tfar = t;
  rtcFilterIntersection(args, &filter);
  if (valid == -1)
    rh->hit = candidate;
  else
    rh->ray.tfar = old_tfar;
}

void sphere_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* s = static_cast<const Sphere*>(args->geometryUserPtr);
  RTCRay* ray = reinterpret_cast<RTCRay*>(args->ray);
  const float ox = ray->org_x - s->cx, oy = ray->org_y - 0.5f, oz = ray->org_z;
  const float a = ray->dir_x * ray->dir_x + ray->dir_y * ray->dir_y + ray->dir_z * ray->dir_z;
  const float b = 2 * (ox * ray->dir_x + oy * ray->dir_y + oz * ray->dir_z);
  const float c = ox * ox + oy * oy + oz * oz - 0.0625f;
  if (b * b - 4 * a * c >= 0) ray->tfar = -INFINITY;
}

// Rejects sphere hits whose normal points up (the sphere's upper half).
void reject_upper_half(const RTCFilterFunctionNArguments* args) {
  if (RTCHitN_Ng_y(args->hit, args->N, 0) > 0) args->valid[0] = 0;
}

void print_hit(const char* label, RTCScene scene, float x, float y, unsigned mask) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray = {x, y, 5, 0, 0, 0, -1, 0, INFINITY, mask, 0, 0};
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &context, &rh);
  RTCRay shadow = rh.ray;
  shadow.tfar = INFINITY;
  rtcOccluded1(scene, &context, &shadow);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
    std::printf("%-28s (%.3f, %.3f) mask %x: miss, occluded %d\n", label, x, y, mask, shadow.tfar < 0);
    return;
  }
  const float length = std::sqrt(rh.hit.Ng_x * rh.hit.Ng_x + rh.hit.Ng_y * rh.hit.Ng_y + rh.hit.Ng_z * rh.hit.Ng_z);
  std::printf("%-28s (%.3f, %.3f) mask %x: t %.4f geom %u prim %u inst %d u %.3f v %.3f Ng (%.3f %.3f %.3f) occluded %d\n",
              label, x, y, mask, rh.ray.tfar, rh.hit.geomID, rh.hit.primID, int(rh.hit.instID[0]), rh.hit.u, rh.hit.v,
              rh.hit.Ng_x / length, rh.hit.Ng_y / length, rh.hit.Ng_z / length, shadow.tfar < 0);
}

}  // namespace

int main() {
  device = rtcNewDevice("threads=1");

  // Static geometry with three masks: stacked squares at z = 0, 1, 2 over x in [0, 1].
  RTCScene masked = rtcNewScene(device);
  const unsigned masks[3] = {0x1, 0x2, 0x4};
  for (int i = 0; i < 3; ++i) {
    RTCGeometry g = square(0, float(i), i == 1, masks[i]);
    rtcCommitGeometry(g);
    rtcAttachGeometry(masked, g);
    rtcReleaseGeometry(g);
  }
  // A filtered square beside them, and a quad.
  RTCGeometry filtered = square(2, 0, false, 0xFFFFFFFF);
  rtcSetGeometryIntersectFilterFunction(filtered, reject_prim_one);
  rtcSetGeometryOccludedFilterFunction(filtered, reject_prim_one);
  rtcCommitGeometry(filtered);
  const unsigned filtered_id = rtcAttachGeometry(masked, filtered);
  rtcReleaseGeometry(filtered);
  RTCGeometry quad = square(4, 0.5f, true, 0xFFFFFFFF);
  rtcCommitGeometry(quad);
  rtcAttachGeometry(masked, quad);
  rtcReleaseGeometry(quad);
  rtcCommitScene(masked);
  for (unsigned mask : {0xFFFFFFFFu, 0x1u, 0x2u, 0x4u, 0x3u, 0x8u}) print_hit("masks", masked, 0.3f, 0.2f, mask);
  print_hit("filter keeps prim 0", masked, 2.7f, 0.2f, ~0u);
  print_hit("filter rejects prim 1", masked, 2.2f, 0.7f, ~0u);
  print_hit("quad first half", masked, 4.7f, 0.2f, ~0u);
  print_hit("quad second half", masked, 4.2f, 0.7f, ~0u);

  // Disable the filtered square, then enable it again.
  rtcDisableGeometry(rtcGetGeometry(masked, filtered_id));
  rtcCommitScene(masked);
  print_hit("disabled", masked, 2.7f, 0.2f, ~0u);
  rtcEnableGeometry(rtcGetGeometry(masked, filtered_id));
  rtcCommitScene(masked);
  print_hit("enabled again", masked, 2.7f, 0.2f, ~0u);

  // Instances of the merged scene, one shifted by 10 in x.
  RTCScene world = rtcNewScene(device);
  for (int i = 0; i < 2; ++i) {
    RTCGeometry instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, masked);
    const float xfm[12] = {1, 0, 0, 10.0f * i, 0, 1, 0, 0, 0, 0, 1, 0};
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xfm);
    rtcCommitGeometry(instance);
    rtcAttachGeometry(world, instance);
    rtcReleaseGeometry(instance);
  }
  // User geometry: two spheres behind the squares' x range, the second filtered.
  static Sphere spheres[2] = {{7.0f, 0}, {8.0f, 0}};
  for (int i = 0; i < 2; ++i) {
    RTCGeometry user = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(user, 1);
    rtcSetGeometryUserData(user, &spheres[i]);
    rtcSetGeometryBoundsFunction(user, sphere_bounds, nullptr);
    rtcSetGeometryIntersectFunction(user, sphere_intersect);
    rtcSetGeometryOccludedFunction(user, sphere_occluded);
    if (i == 1) rtcSetGeometryIntersectFilterFunction(user, reject_upper_half);
    rtcCommitGeometry(user);
    spheres[i].geom_id = rtcAttachGeometry(world, user);
    rtcReleaseGeometry(user);
  }
  rtcCommitScene(world);
  print_hit("instance 0, masked part", world, 0.3f, 0.2f, 0x2);
  print_hit("instance 1, quad", world, 14.7f, 0.2f, ~0u);
  print_hit("instance 1, filter", world, 12.2f, 0.7f, ~0u);
  print_hit("user sphere", world, 7.0f, 0.6f, ~0u);
  print_hit("user sphere, filter keeps", world, 8.0f, 0.4f, ~0u);
  print_hit("user sphere, filter rejects", world, 8.0f, 0.6f, ~0u);

  // A mesh that moves, refitted: the masked scene made dynamic, the quad lifted by 2.
  rtcSetSceneFlags(masked, RTC_SCENE_FLAG_DYNAMIC);
  RTCGeometry moved = rtcGetGeometry(masked, 4);
  auto* v = static_cast<float*>(rtcGetGeometryBufferData(moved, RTC_BUFFER_TYPE_VERTEX, 0));
  for (int i = 0; i < 4; ++i) v[3 * i + 2] += 2.0f;
  rtcUpdateGeometryBuffer(moved, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(moved);
  rtcCommitScene(masked);
  rtcCommitScene(world);
  print_hit("moved quad", masked, 4.7f, 0.2f, ~0u);
  print_hit("moved quad, instanced", world, 14.7f, 0.2f, ~0u);
  RTCBounds bounds;
  rtcGetSceneBounds(masked, &bounds);
  std::printf("bounds (%.3f %.3f %.3f) (%.3f %.3f %.3f)\n", bounds.lower_x, bounds.lower_y, bounds.lower_z,
              bounds.upper_x, bounds.upper_y, bounds.upper_z);
  std::printf("error %d\n", int(rtcGetDeviceError(device)));

  rtcReleaseScene(world);
  rtcReleaseScene(masked);
  rtcReleaseDevice(device);
  return 0;
}
