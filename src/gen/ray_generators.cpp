// Ray sets: primary, diffuse, shadow and random (see ray_generators.hpp).
//
// All four are functions of the target's box (a mesh's bounding box or a
// scene's world box), its primary hits and the seed; random numbers come
// from the portable source in random.hpp, so a seed gives the same rays
// everywhere (given the same primary hits).
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/hemisphere.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "random.hpp"

namespace rtaccel::gen {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The box the rays are placed around: the target's bounds, or the unit cube
// when it is empty (a mesh with no valid triangle) or too large for floats,
// so that no ray is ever built from an infinite or NaN coordinate.
struct SceneFrame {
  Aabb box;
  Vec3f centre;
  float diagonal = 1.0f;
};

SceneFrame scene_frame(const Aabb& bounds) {
  SceneFrame frame;
  frame.box = bounds;
  float diagonal = frame.box.is_empty() ? 0.0f : length(frame.box.extent());
  if (!(diagonal > 0.0f) || !std::isfinite(diagonal) || !is_finite(frame.box.center())) {
    frame.box = Aabb{Vec3f(0.0f), Vec3f(1.0f)};
    diagonal = length(frame.box.extent());
  }
  frame.centre = frame.box.center();
  frame.diagonal = diagonal;
  return frame;
}

// The camera sits on a 3/4 view from above, right and in front (+z), looking
// at the box centre with a 45 degree vertical field of view. Its distance,
// 1.31 box diagonals, is the one at which the box's bounding sphere (radius
// half a diagonal) just fits the vertical field of view: 0.5 / sin(22.5 deg)
// = 1.3066, rounded up. So the camera is always outside the box and the
// whole box is always in view, filling the image as far as a sphere can.
constexpr Vec3f kCameraDirection{0.6f, 0.5f, 1.0f};
constexpr float kCameraDistance = 1.31f;
// tan(22.5 degrees) = sqrt(2) - 1, written out so no libm call is involved.
constexpr float kTanHalfFov = 0.41421356237309504880f;

// The point light is above the box and off to the side opposite the camera
// in x, one diagonal from the centre: outside the box, and at an angle to the
// view, so that the shadow rays are a mix of occluded and unoccluded ones.
constexpr Vec3f kLightDirection{-0.5f, 1.0f, 0.3f};
constexpr float kLightDistance = 1.0f;

// Origins of secondary rays are lifted off the surface along the normal, on
// the side the primary ray came from, so that they do not hit their own
// triangle again; their tmin is then 0. The lift must beat the rounding error
// of the hit point, a few ulps of the largest coordinate, and should stay
// small next to the triangles: 1e-5 of the box diagonal (about 140 float ulps
// for a scene in the unit cube), and at least 4e-6 of the largest coordinate
// magnitude (about 32 ulps) for a mesh far from the origin.
constexpr float kOffsetOfDiagonal = 1e-5f;
constexpr float kOffsetOfMagnitude = 4e-6f;

float surface_offset(const SceneFrame& frame) {
  float magnitude = 0.0f;
  for (int axis = 0; axis < 3; ++axis) {
    magnitude = std::max({magnitude, std::fabs(frame.box.min[axis]), std::fabs(frame.box.max[axis])});
  }
  return std::max(kOffsetOfDiagonal * frame.diagonal, kOffsetOfMagnitude * magnitude);
}

// Shadow rays stop this fraction of their length short of the light.
constexpr float kShadowShortfall = 1e-4f;

std::vector<Ray> primary_rays(const SceneFrame& frame, const RayOptions& options) {
  const Vec3f eye = frame.centre + normalize(kCameraDirection) * (kCameraDistance * frame.diagonal);
  const Vec3f forward = normalize(frame.centre - eye);
  const Vec3f right = normalize(cross(forward, Vec3f(0.0f, 1.0f, 0.0f)));
  const Vec3f up = cross(right, forward);
  const float aspect = float(options.width) / float(options.height);

  std::vector<Ray> rays;
  rays.reserve(std::size_t(options.width) * options.height);
  for (unsigned row = 0; row < options.height; ++row) {
    // Row 0 is the top of the image.
    const float sy = (1.0f - 2.0f * (float(row) + 0.5f) / float(options.height)) * kTanHalfFov;
    for (unsigned col = 0; col < options.width; ++col) {
      const float sx =
          (2.0f * (float(col) + 0.5f) / float(options.width) - 1.0f) * kTanHalfFov * aspect;
      Ray ray;
      ray.org = eye;
      ray.dir = normalize(forward + right * sx + up * sy);
      ray.tmin = 0.0f;
      ray.tmax = kInf;
      rays.push_back(ray);
    }
  }
  return rays;
}

// Where a primary ray hit, and the unit geometric normal facing the ray.
struct SurfacePoint {
  Vec3f position;
  Vec3f normal;
};

// False for a miss, or for a hit that does not name a usable triangle.
bool surface_point(const TraceTarget& target, const Ray& ray, const Hit& hit, SurfacePoint& out) {
  std::array<Vec3f, 3> corners;
  if (!hit.is_hit() || !std::isfinite(hit.t) || !target.triangle(hit, corners)) return false;
  const Vec3f a = corners[0], b = corners[1], c = corners[2];
  Vec3f n = cross(b - a, c - a);
  const float n_length = length(n);
  if (!(n_length > 0.0f) || !std::isfinite(n_length)) return false;
  n = n / n_length;
  if (dot(n, ray.dir) > 0.0f) n = -n;
  // The barycentric point lies on the triangle's plane up to rounding, which
  // is closer than org + t * dir when the ray came from far away.
  const float w = 1.0f - hit.u - hit.v;
  Vec3f p = a * w + b * hit.u + c * hit.v;
  if (!is_finite(p)) p = ray.org + ray.dir * hit.t;
  if (!is_finite(p)) return false;
  out = {p, n};
  return true;
}

Ray random_ray(Random& random, const SceneFrame& frame) {
  Ray ray;
  ray.org = random.in_box(frame.box.min, frame.box.max);
  ray.dir = random.unit_vector();
  ray.tmin = 0.0f;
  ray.tmax = kInf;
  return ray;
}

Ray ray_to_light(Vec3f origin, Vec3f light) {
  const Vec3f to_light = light - origin;
  const float distance = length(to_light);
  Ray ray;
  ray.org = origin;
  ray.dir = to_light / distance;  // the light is outside the box: distance > 0
  ray.tmin = 0.0f;
  ray.tmax = distance * (1.0f - kShadowShortfall);
  return ray;
}

// Streams that separate the ray kinds for one seed.
constexpr std::uint64_t kDiffuseStream = 0x646966667573ull;  // "diffus"
constexpr std::uint64_t kShadowStream = 0x736861646f77ull;   // "shadow"
constexpr std::uint64_t kRandomStream = 0x72616e646f6dull;   // "random"

}  // namespace

RayKind parse_ray_kind(const std::string& name) {
  if (name == "primary") return RayKind::primary;
  if (name == "diffuse") return RayKind::diffuse;
  if (name == "shadow") return RayKind::shadow;
  if (name == "random") return RayKind::random;
  throw std::invalid_argument("unknown ray kind \"" + name +
                              "\" (expected primary, diffuse, shadow or random)");
}

const char* to_string(RayKind kind) {
  switch (kind) {
    case RayKind::primary: return "primary";
    case RayKind::diffuse: return "diffuse";
    case RayKind::shadow: return "shadow";
    case RayKind::random: return "random";
  }
  return "unknown";
}

bool mesh_triangle(const TriangleMesh& mesh, const Hit& hit, std::array<Vec3f, 3>& corners) {
  if (!hit.is_hit() || hit.prim >= mesh.triangle_count()) return false;
  const auto& tri = mesh.indices[hit.prim];
  const std::size_t vertex_count = mesh.positions.size();
  if (tri[0] >= vertex_count || tri[1] >= vertex_count || tri[2] >= vertex_count) return false;
  corners = {mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]};
  return true;
}

TraceTarget mesh_target(const TriangleMesh& mesh, const Accelerator& accel) {
  TraceTarget target;
  target.bounds = mesh.bounds();
  target.intersect = [&accel](std::span<const Ray> rays, std::span<Hit> hits) { accel.intersect(rays, hits); };
  target.triangle = [&mesh](const Hit& hit, std::array<Vec3f, 3>& corners) {
    return mesh_triangle(mesh, hit, corners);
  };
  return target;
}

std::vector<Ray> generate_rays(RayKind kind, const TriangleMesh& mesh, const Accelerator& accel,
                               const RayOptions& options) {
  return generate_rays(kind, mesh_target(mesh, accel), options);
}

std::vector<Ray> generate_rays(RayKind kind, const TraceTarget& target, const RayOptions& options) {
  if (options.width == 0 || options.height == 0) return {};
  const SceneFrame frame = scene_frame(target.bounds);
  const std::size_t count = std::size_t(options.width) * options.height;

  if (kind == RayKind::random) {
    Random random(options.seed, kRandomStream);
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t i = 0; i < count; ++i) rays.push_back(random_ray(random, frame));
    return rays;
  }

  std::vector<Ray> rays = primary_rays(frame, options);
  if (kind == RayKind::primary) return rays;

  std::vector<Hit> hits(rays.size());
  target.intersect(rays, hits);

  const float offset = surface_offset(frame);
  const Vec3f light = frame.centre + normalize(kLightDirection) * (kLightDistance * frame.diagonal);
  Random random(options.seed, kind == RayKind::diffuse ? kDiffuseStream : kShadowStream);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    SurfacePoint surface;
    const bool hit = surface_point(target, rays[i], hits[i], surface);
    if (kind == RayKind::diffuse) {
      if (hit) {
        Ray ray;
        ray.org = surface.position + surface.normal * offset;
        ray.dir = cosine_direction(surface.normal, [&](float& x, float& y) { random.in_disk(x, y); });
        ray.tmin = 0.0f;
        ray.tmax = kInf;
        rays[i] = ray;
      } else {
        rays[i] = random_ray(random, frame);
      }
    } else {
      const Vec3f origin = hit ? surface.position + surface.normal * offset
                               : random.in_box(frame.box.min, frame.box.max);
      rays[i] = ray_to_light(origin, light);
    }
  }
  return rays;
}

}  // namespace rtaccel::gen
