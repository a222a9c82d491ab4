#include "bench/motions.hpp"

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "bench/random_stream.hpp"

namespace rtaccel::bench {
namespace {

// One full turn between the ends of the axis at t = 1.
constexpr double kTwistTurns = 1.0;

}  // namespace

Motion twist_motion(const TriangleMesh& mesh) {
  Motion motion;
  motion.name = "twist";
  motion.rest = mesh;
  const Aabb box = mesh.bounds();
  const int axis = box.largest_axis();
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // the plane the vertices turn in
  const Vec3f centre = box.center();
  const double low = box.min[axis], extent = std::max(1e-30, double(box.extent()[axis]));
  auto rest = std::make_shared<const std::vector<Vec3f>>(mesh.positions);
  motion.positions = [rest, axis, u, v, centre, low, extent](double t, std::vector<Vec3f>& out) {
    out.resize(rest->size());
    for (std::size_t i = 0; i < rest->size(); ++i) {
      const Vec3f p = (*rest)[i];
      const double along = (double(p[axis]) - low) / extent;  // 0 at one end, 1 at the other
      const double angle = 2 * std::numbers::pi * kTwistTurns * t * (along - 0.5);
      const double c = std::cos(angle), s = std::sin(angle);
      const double du = double(p[u]) - centre[u], dv = double(p[v]) - centre[v];
      Vec3f q = p;
      q[u] = float(centre[u] + c * du - s * dv);
      q[v] = float(centre[v] + s * du + c * dv);
      out[i] = q;
    }
  };
  return motion;
}

Motion explode_motion(const TriangleMesh& mesh, std::uint64_t seed) {
  Motion motion;
  motion.name = "explode";
  // The soup: valid triangles only, each with its own vertices.
  TriangleMesh soup;
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i) {
    if (mesh.classify(i) != TriangleFlag::valid) continue;
    const auto base = std::uint32_t(soup.positions.size());
    for (const std::uint32_t vertex : mesh.indices[i]) soup.positions.push_back(mesh.positions[vertex]);
    soup.indices.push_back({base, base + 1, base + 2});
  }
  const Aabb box = soup.bounds();
  const Vec3f centre = box.center();
  const float diagonal = box.is_empty() ? 1.0f : length(box.extent());
  // Per triangle: its velocity over the whole animation.
  auto velocity = std::make_shared<std::vector<Vec3f>>(soup.triangle_count());
  RandomStream random(seed, 0x6578706c6f6465ull);  // "explode"
  for (std::size_t i = 0; i < soup.triangle_count(); ++i) {
    const auto& tri = soup.indices[i];
    const Vec3f centroid = (soup.positions[tri[0]] + soup.positions[tri[1]] + soup.positions[tri[2]]) / 3.0f;
    Vec3f direction = centroid - centre;
    const float distance = length(direction);
    direction = distance > 0 ? direction / distance : Vec3f(0, 1, 0);
    (*velocity)[i] = direction * float((0.5 + random.uniform()) * diagonal);
  }
  auto rest = std::make_shared<const std::vector<Vec3f>>(soup.positions);
  motion.rest = std::move(soup);
  motion.positions = [rest, velocity](double t, std::vector<Vec3f>& out) {
    out.resize(rest->size());
    for (std::size_t i = 0; i < rest->size(); ++i) out[i] = (*rest)[i] + (*velocity)[i / 3] * float(t);
  };
  return motion;
}

Motion make_motion(const std::string& name, const TriangleMesh& mesh, std::uint64_t seed) {
  if (name == "twist") return twist_motion(mesh);
  if (name == "explode") return explode_motion(mesh, seed);
  throw std::invalid_argument("unknown motion \"" + name + "\" (expected twist or explode)");
}

}  // namespace rtaccel::bench
