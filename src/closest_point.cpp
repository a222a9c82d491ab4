#include "rtaccel/closest_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "batch.hpp"
#include "rtaccel/bvh/binned_sah_builder.hpp"

namespace rtaccel {

namespace {

struct Point3 {
  double x, y, z;
};
Point3 operator-(Point3 a, Point3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Point3 operator+(Point3 a, Point3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Point3 operator*(double s, Point3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(Point3 a, Point3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Point3 widen(Vec3f p) { return {p.x, p.y, p.z}; }

struct TrianglePoint {
  Point3 point;
  double u, v;  // weights of b and c
};

// The point of triangle abc nearest to p, by the Voronoi regions of its
// corners, edges and face (Ericson, "Real-Time Collision Detection", 5.1.5).
TrianglePoint closest_on_triangle(Point3 p, Point3 a, Point3 b, Point3 c) {
  const Point3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, 0, 0};
  const Point3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    return {a + t * ab, t, 0};
  }
  const Point3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    return {a + t * ac, 0, t};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + t * (c - b), 1 - t, t};
  }
  const double denominator = 1 / (va + vb + vc);
  const double v = vb * denominator, w = vc * denominator;
  return {a + v * ab + w * ac, v, w};
}

// Squared distance from p to the box (0 inside), in float: each term's
// rounding is far below kPruneMargin, so a box is skipped only when it is
// farther than the best triangle by more than rounding.
inline float box_distance_squared(Vec3f p, const bvh::Bvh2Node& node) {
  const float dx = std::max({node.bounds_min.x - p.x, p.x - node.bounds_max.x, 0.0f});
  const float dy = std::max({node.bounds_min.y - p.y, p.y - node.bounds_max.y, 0.0f});
  const float dz = std::max({node.bounds_min.z - p.z, p.z - node.bounds_max.z, 0.0f});
  return dx * dx + dy * dy + dz * dz;
}
constexpr double kPruneMargin = 1.0 + 0x1p-16;

ClosestPoint no_point() {
  ClosestPoint none;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  none.point = {nan, nan, nan};
  none.distance = std::numeric_limits<float>::infinity();
  return none;
}

}  // namespace

ClosestPointQuery::ClosestPointQuery(const TriangleMesh& mesh, unsigned threads) : threads_(threads) {
  BuildOptions options;
  options.threads = threads;
  bvh_ = bvh::BinnedSahBuilder(options).build(mesh);
}

ClosestPoint ClosestPointQuery::closest(Vec3f query) const {
  if (bvh_.nodes.empty() || !is_finite(query)) return no_point();
  const Point3 p = widen(query);
  double best = std::numeric_limits<double>::infinity();
  std::uint32_t best_index = 0;
  TrianglePoint best_point{};
  bool found = false;
  // Nearest first: the nearer child is walked first and the farther waits
  // on the stack with its distance; boxes farther than the best triangle
  // (by more than kPruneMargin) are skipped, equal ones not: a lower index
  // at the same distance wins.
  struct Pending {
    std::uint32_t node;
    float distance;
  };
  Pending stack[2 * bvh::kTraversalStackSize + 2];
  int size = 0;
  stack[size++] = {0, box_distance_squared(query, bvh_.nodes[0])};
  while (size > 0) {
    const Pending at = stack[--size];
    if (double(at.distance) > best * kPruneMargin) continue;
    const bvh::Bvh2Node& node = bvh_.nodes[at.node];
    if (node.is_leaf()) {
      for (std::uint32_t i = node.first_index; i < node.first_index + node.triangle_count; ++i) {
        const TriangleVertices& tri = bvh_.triangles[i];
        const TrianglePoint candidate = closest_on_triangle(p, widen(tri.v0), widen(tri.v1), widen(tri.v2));
        const Point3 offset = candidate.point - p;
        const double distance = dot(offset, offset);
        if (distance < best || (distance == best && found && bvh_.triangle_ids[i] < bvh_.triangle_ids[best_index])) {
          best = distance;
          best_index = i;
          best_point = candidate;
          found = true;
        }
      }
      continue;
    }
    const std::uint32_t left = node.first_index, right = node.first_index + 1;
    const float left_distance = box_distance_squared(query, bvh_.nodes[left]);
    const float right_distance = box_distance_squared(query, bvh_.nodes[right]);
    const double limit = best * kPruneMargin;
    // The nearer child last, so that it is taken next.
    const bool left_first = left_distance <= right_distance;
    const Pending near_child = left_first ? Pending{left, left_distance} : Pending{right, right_distance};
    const Pending far_child = left_first ? Pending{right, right_distance} : Pending{left, left_distance};
    if (double(far_child.distance) <= limit) stack[size++] = far_child;
    if (double(near_child.distance) <= limit) stack[size++] = near_child;
  }
  if (!found) return no_point();
  ClosestPoint result;
  result.point = {float(best_point.point.x), float(best_point.point.y), float(best_point.point.z)};
  result.distance = float(std::sqrt(best));
  result.prim = bvh_.triangle_ids[best_index];
  result.u = float(best_point.u);
  result.v = float(best_point.v);
  return result;
}

namespace {

// Ten bits of x spread to every third bit.
std::uint32_t spread_bits(std::uint32_t x) {
  x &= 1023u;
  x = (x | (x << 16)) & 0x030000FFu;
  x = (x | (x << 8)) & 0x0300F00Fu;
  x = (x | (x << 4)) & 0x030C30C3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

// A 30-bit Morton code of p in the box (clamped to it; 0 for a non-finite p).
std::uint32_t morton_code(Vec3f p, const Aabb& box) {
  std::uint32_t code = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const float extent = box.max[axis] - box.min[axis];
    const float unit = extent > 0 ? (p[axis] - box.min[axis]) / extent : 0.0f;
    const float cell = std::clamp(unit, 0.0f, 1.0f) * 1023.0f;  // NaN clamps to NaN: the test below
    code |= spread_bits(cell >= 0.0f ? std::uint32_t(cell) : 0u) << (2 - axis);
  }
  return code;
}

}  // namespace

void ClosestPointQuery::closest(std::span<const Vec3f> points, std::span<ClosestPoint> out) const {
  if (points.size() != out.size())
    throw std::invalid_argument("closest points: " + std::to_string(points.size()) + " points but " +
                                std::to_string(out.size()) + " results");
  // Large batches in the order of a Morton curve through the tree's box:
  // neighbouring queries walk the same nodes while they are in cache
  // (armadillo, 200k points uniform in its box: 1.2-1.4x the rate in the
  // caller's order). Each answer is its point's alone, so the order changes
  // nothing else.
  constexpr std::size_t kOrderedBatch = 4096;
  if (points.size() < kOrderedBatch || points.size() > 0xFFFFFFFFu || bvh_.nodes.empty()) {
    detail::for_each_ray_parallel(threads_, points.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) out[i] = closest(points[i]);
    });
    return;
  }
  const Aabb box = bvh_.nodes[0].bounds();
  std::vector<std::uint64_t> order(points.size());  // code << 32 | index
  detail::for_each_ray_parallel(threads_, points.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) order[i] = std::uint64_t(morton_code(points[i], box)) << 32 | i;
  });
  std::sort(order.begin(), order.end());
  detail::for_each_ray_parallel(threads_, points.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const auto i = static_cast<std::uint32_t>(order[k]);  // the index below the code
      out[i] = closest(points[i]);
    }
  });
}

}  // namespace rtaccel
