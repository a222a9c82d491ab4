#include "bench/forest.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "bench/random_stream.hpp"
#include "rtaccel/gen/hemisphere.hpp"

namespace rtaccel::bench {
namespace {

constexpr float kSpacing = 1.2f;      // world units between neighbouring trees, on average
constexpr float kSwayRadius = 0.15f;  // of the circle a tree's base sways on
constexpr float kSwayPerFrame = 0.7f;  // radians of the sway per frame
constexpr float kTurnPerFrame = 0.05f;  // radians of yaw per frame
const Vec3f kSun = normalize(Vec3f(-0.4f, 1.0f, 0.3f));

using Matrix3 = std::array<std::array<float, 3>, 3>;

Matrix3 multiply(const Matrix3& a, const Matrix3& b) {
  Matrix3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

// Rotation by `angle` about the unit vector `axis` (Rodrigues).
Matrix3 rotation(Vec3f axis, float angle) {
  const float c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const float x = axis.x, y = axis.y, z = axis.z;
  return {{{t * x * x + c, t * x * y - s * z, t * x * z + s * y},
           {t * x * y + s * z, t * y * y + c, t * y * z - s * x},
           {t * x * z - s * y, t * y * z + s * x, t * z * z + c}}};
}

}  // namespace

Transform3x4 Forest::transform(std::size_t index, unsigned frame) const {
  const ForestTree& tree = trees[index];
  const Aabb& box = mesh_bounds[tree.mesh];
  const float diagonal = std::max(1e-30f, length(box.extent()));
  const float scale = tree.size / diagonal;
  const Vec3f anchor{box.center().x, box.min.y, box.center().z};  // the mesh's foot
  const Vec3f tilt_axis{std::cos(tree.tilt_direction), 0.0f, std::sin(tree.tilt_direction)};
  const Matrix3 turn = multiply(rotation({0, 1, 0}, tree.yaw + kTurnPerFrame * float(frame)),
                                rotation(tilt_axis, tree.tilt));
  const float sway = tree.phase + kSwayPerFrame * float(frame);
  const Vec3f place = tree.place + Vec3f(std::sin(sway) - std::sin(tree.phase), 0.0f,
                                         std::cos(sway) - std::cos(tree.phase)) * kSwayRadius;
  Transform3x4 result;
  for (int row = 0; row < 3; ++row) {
    float moved = 0;
    for (int column = 0; column < 3; ++column) {
      const float element = turn[row][column] * scale;
      result.m[row * 4 + column] = element;
      moved += element * anchor[column];
    }
    result.m[row * 4 + 3] = place[row] - moved;
  }
  return result;
}

Forest make_forest(std::vector<TriangleMesh> meshes, std::size_t count, std::uint64_t seed) {
  if (meshes.empty()) throw std::invalid_argument("forest: no meshes");
  Forest forest;
  for (const TriangleMesh& mesh : meshes) {
    const Aabb box = mesh.bounds();
    if (box.is_empty()) throw std::invalid_argument("forest: a mesh has no valid triangle");
    forest.mesh_bounds.push_back(box);
  }
  forest.meshes = std::move(meshes);
  forest.side = kSpacing * std::sqrt(float(std::max<std::size_t>(count, 1)));
  const float half = forest.side / 2;
  forest.ground.positions = {{-half, 0, -half}, {half, 0, -half}, {half, 0, half}, {-half, 0, half}};
  forest.ground.indices = {{0, 2, 1}, {0, 3, 2}};  // facing up

  RandomStream random(seed, 0x666f72657374ull);  // "forest"
  const double pi = std::numbers::pi;
  forest.trees.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    ForestTree& tree = forest.trees[i];
    tree.mesh = std::uint32_t(i % forest.meshes.size());
    tree.place = {float(random.uniform(-half, half)), 0.0f, float(random.uniform(-half, half))};
    tree.yaw = float(random.uniform(0, 2 * pi));
    tree.tilt = float(random.uniform(0, 0.25));
    tree.tilt_direction = float(random.uniform(0, 2 * pi));
    tree.size = float(random.uniform(0.6, 1.6));
    tree.phase = float(random.uniform(0, 2 * pi));
  }
  return forest;
}

std::vector<Ray> forest_primary_rays(const Forest& forest, unsigned width, unsigned height) {
  const float side = forest.side;
  const Vec3f eye{0.0f, 0.15f * side, 0.55f * side};
  const Vec3f target{0.0f, 0.0f, 0.05f * side};
  const Vec3f forward = normalize(target - eye);
  const Vec3f right = normalize(cross(forward, Vec3f(0, 1, 0)));
  const Vec3f up = cross(right, forward);
  constexpr float kTanHalfFov = 0.41421356f;  // 45 degrees vertically
  const float aspect = float(width) / float(height);
  std::vector<Ray> rays;
  rays.reserve(std::size_t(width) * height);
  for (unsigned row = 0; row < height; ++row) {
    const float sy = (1.0f - 2.0f * (float(row) + 0.5f) / float(height)) * kTanHalfFov;
    for (unsigned col = 0; col < width; ++col) {
      const float sx = (2.0f * (float(col) + 0.5f) / float(width) - 1.0f) * kTanHalfFov * aspect;
      Ray ray;
      ray.org = eye;
      ray.dir = normalize(forward + right * sx + up * sy);
      rays.push_back(ray);
    }
  }
  return rays;
}

std::vector<Ray> forest_secondary_rays(const Forest& forest, unsigned frame, const std::vector<Ray>& primary,
                                       const std::vector<Hit>& hits, ForestBounce bounce, std::uint64_t seed) {
  RandomStream random(seed, bounce == ForestBounce::diffuse ? 0x646966667573ull : 0x736861646f77ull);
  const float half = forest.side / 2;
  std::vector<Ray> rays(primary.size());
  for (std::size_t i = 0; i < primary.size(); ++i) {
    const Hit& hit = hits[i];
    Ray& ray = rays[i];
    if (!hit.is_hit()) {
      ray.org = {float(random.uniform(-half, half)), 10.0f, float(random.uniform(-half, half))};
      ray.dir = {0, -1, 0};
      continue;
    }
    // The triangle in world space: the ground's, or the tree's mesh moved by its transform.
    Vec3f a, b, c;
    if (hit.inst == kInvalidId) {
      const auto& tri = forest.ground.indices[hit.prim];
      a = forest.ground.positions[tri[0]];
      b = forest.ground.positions[tri[1]];
      c = forest.ground.positions[tri[2]];
    } else {
      const Transform3x4 place = forest.transform(hit.inst, frame);
      const TriangleMesh& mesh = forest.meshes[forest.trees[hit.inst].mesh];
      const auto& tri = mesh.indices[hit.prim];
      a = place.point(mesh.positions[tri[0]]);
      b = place.point(mesh.positions[tri[1]]);
      c = place.point(mesh.positions[tri[2]]);
    }
    Vec3f n = normalize(cross(b - a, c - a));
    if (dot(n, primary[i].dir) > 0) n = -n;
    const Vec3f p = a * (1 - hit.u - hit.v) + b * hit.u + c * hit.v;
    // Lifted off the surface by some 32 float ulps of its coordinates.
    const float offset = 4e-6f * std::max(1.0f, max_abs_component(p));
    ray.org = p + n * offset;
    // Rejection from the square: a point uniform in the unit disk.
    const auto disk_point = [&](float& x, float& y) {
      do {
        x = float(random.uniform(-1, 1));
        y = float(random.uniform(-1, 1));
      } while (x * x + y * y >= 1.0f);
    };
    ray.dir = bounce == ForestBounce::diffuse ? gen::cosine_direction(n, disk_point) : kSun;
    if (!is_finite(ray.org) || !is_finite(ray.dir)) ray = Ray{{0, 10, 0}, 0, {0, -1, 0}};
  }
  return rays;
}

}  // namespace rtaccel::bench
