// The closest-point walk, included inside an instruction-set namespace by
// closest_point_portable.cpp and closest_point_avx2.cpp (as the wide
// kernels are, see bvh/wide_kernel_avx2.cpp): the same source compiled for
// the baseline and for AVX2, whose three-operand forms and 8-wide registers
// make it 1.35x as fast (armadillo, 200k points in its box, one thread).
// Neither uses FMA or approximations, so both give the same answers to the
// bit. closest_point_includes.hpp comes first, outside the namespace.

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

constexpr double kPruneMargin = 1.0 + 0x1p-16;

// The wide kernels' SIMD helpers (GCC/Clang vector extensions over SSE2 or
// AVX2, or scalar code off x86).
namespace simd {
#include "../bvh/wide_simd.hpp"
}  // namespace simd
using simd::Float4;
using simd::Float8;

// Squared distance from p to the box [low, high] per lane (0 inside), in
// float: each term's rounding is far below kPruneMargin, so a box is skipped
// only when it is farther than the best triangle by more than rounding. A
// distance past the float range (coordinates beyond 1e19) comes out
// infinite, and an infinite distance never prunes (see within_limit).
template <class F>
[[gnu::always_inline]] inline F box_distance_squared(const F (&p)[3], const F (&low)[3], const F (&high)[3]) {
  F squared = simd::splat<F>(0.0f);
  for (int axis = 0; axis < 3; ++axis) {
    const F gap = simd::max_keep(simd::max_keep(low[axis] - p[axis], p[axis] - high[axis]), simd::splat<F>(0.0f));
    squared += gap * gap;
  }
  return squared;
}

// The least float at or above a double limit (+inf above the float range).
inline float float_limit(double limit) {
  const float rounded = static_cast<float>(limit);
  // The next float up: limits are never negative.
  return double(rounded) < limit ? std::bit_cast<float>(std::bit_cast<std::uint32_t>(rounded) + 1) : rounded;
}
// Bit i set where lane i's distance is within the limit, or infinite.
template <class F>
[[gnu::always_inline]] inline unsigned within_limit(F distance, float limit) {
  const F bound = simd::splat<F>(limit), infinite = simd::splat<F>(std::numeric_limits<float>::infinity());
  return simd::mask_bits((distance <= bound) | (distance == infinite));
}
inline bool within_limit(float distance, float limit) {
  return distance <= limit || distance == std::numeric_limits<float>::infinity();
}

// The nearest triangle found so far.
struct Nearest {
  double distance_squared = std::numeric_limits<double>::infinity();
  std::uint32_t prim = kInvalidPrim;  // mesh index
  TriangleVertices triangle{};
  TrianglePoint point{};
  // Boxes farther than this (squared, by more than kPruneMargin) hold no
  // nearer triangle; kept with the best, as it is read at every box.
  float limit = std::numeric_limits<float>::infinity();
  bool found() const { return prim != kInvalidPrim; }
};

// Tries a triangle against the best so far: nearer wins, and at the same
// distance the lower mesh index.
inline void try_triangle(Point3 p, const TriangleVertices& tri, std::uint32_t prim, Nearest& best) {
  const TrianglePoint candidate = closest_on_triangle(p, widen(tri.v0), widen(tri.v1), widen(tri.v2));
  const Point3 offset = candidate.point - p;
  const double distance = dot(offset, offset);
  if (distance < best.distance_squared || (distance == best.distance_squared && prim < best.prim))
    best = {distance, prim, tri, candidate, float_limit(distance * kPruneMargin)};
}

// The triangles of one pack: those whose corners' box is within the best
// distance get the exact test (most of a leaf is farther by its box alone).
inline void try_pack(const Float4 (&p4)[3], Point3 p, const bvh::TrianglePack& pack, Nearest& best) {
  Float4 low[3], high[3];
  for (int axis = 0; axis < 3; ++axis) {
    const Float4 a = simd::load<Float4>(pack.v0[axis]), b = simd::load<Float4>(pack.v1[axis]),
                 c = simd::load<Float4>(pack.v2[axis]);
    low[axis] = simd::min_keep(simd::min_keep(a, b), c);
    high[axis] = simd::max_keep(simd::max_keep(a, b), c);
  }
  const unsigned used = simd::mask_bits(simd::load_int4(pack.id) != std::int32_t(kInvalidPrim));
  for (unsigned lanes = within_limit(box_distance_squared(p4, low, high), best.limit) & used; lanes != 0;
       lanes &= lanes - 1) {
    const int lane = std::countr_zero(lanes);
    // A nearer triangle found in this pack tightens the bound for the rest.
    if (lane > 0 && !within_limit(box_distance_squared(p4, low, high)[lane], best.limit)) continue;
    try_triangle(p, pack.vertices(lane), pack.id[lane], best);
  }
}

// The nearest triangle by a walk of the 8-wide tree, the nearest child
// first: a node's children within the best distance (by more than
// kPruneMargin) wait on the stack, the nearest on top, each with its box
// distance, and are skipped when popped if the best has since come nearer;
// equal ones are not skipped, so that a lower index at the same distance
// wins. `seed`, a neighbouring query's answer, is tried first: its distance
// bounds the walk from the start, and changes nothing else.
Nearest nearest_triangle(const bvh::WideBvh<kWidth>& tree, Vec3f query, const Nearest& seed) {
  const Point3 p = widen(query);
  const Float8 p8[3] = {simd::splat<Float8>(query.x), simd::splat<Float8>(query.y), simd::splat<Float8>(query.z)};
  const Float4 p4[3] = {simd::splat<Float4>(query.x), simd::splat<Float4>(query.y), simd::splat<Float4>(query.z)};
  Nearest best;
  if (seed.found()) try_triangle(p, seed.triangle, seed.prim, best);
  struct Pending {
    std::uint32_t ref;
    float distance;
  };
  Pending stack[bvh::kWideStackLevels * (kWidth - 1) + 1];
  int size = 0;
  stack[size++] = {0, 0.0f};
  while (size > 0) {
    const Pending at = stack[--size];
    if (!within_limit(at.distance, best.limit)) continue;
    if (bvh::ChildRef::is_leaf(at.ref)) {
      const std::uint32_t first = bvh::ChildRef::first_pack(at.ref);
      for (std::uint32_t pack = 0; pack < bvh::ChildRef::pack_count(at.ref); ++pack)
        try_pack(p4, p, tree.pack(first, pack), best);
      continue;
    }
    const bvh::WideNode<kWidth>& node = tree.node(at.ref);
    Float8 low[3], high[3];
    for (int axis = 0; axis < 3; ++axis) {
      low[axis] = simd::load<Float8>(node.bounds[axis]);
      high[axis] = simd::load<Float8>(node.bounds[3 + axis]);
    }
    alignas(32) float distance[kWidth];
    const Float8 distances = box_distance_squared(p8, low, high);
    std::memcpy(distance, &distances, sizeof distance);
    // An unused slot holds an empty box (min > max).
    const unsigned used = simd::mask_bits(low[0] <= high[0]);
    // The children to walk, the nearest pushed last (taken next), the others
    // in slot order: sorting them all cost more than it saved.
    Pending children[kWidth];
    int count = 0;
    for (unsigned slots = within_limit(distances, best.limit) & used; slots != 0; slots &= slots - 1) {
      const int slot = std::countr_zero(slots);
      children[count] = {node.child[slot], distance[slot]};
      if (count > 0 && children[count].distance > children[count - 1].distance)
        std::swap(children[count], children[count - 1]);
      ++count;
    }
    for (int c = 0; c < count; ++c) {
      // The memory of what waits is fetched while nearer children are walked.
      const std::uint32_t block = bvh::ChildRef::is_leaf(children[c].ref) ? bvh::ChildRef::first_pack(children[c].ref)
                                                                           : children[c].ref;
      const auto* bytes = reinterpret_cast<const char*>(tree.blocks.data() + block);
      __builtin_prefetch(bytes);
      __builtin_prefetch(bytes + 64);
      __builtin_prefetch(bytes + 128);
      stack[size++] = children[c];
    }
  }
  return best;
}

ClosestPoint answer_of(const Nearest& best) {
  if (!best.found()) return no_point();
  ClosestPoint result;
  result.point = {float(best.point.point.x), float(best.point.point.y), float(best.point.point.z)};
  result.distance = float(std::sqrt(best.distance_squared));
  result.prim = best.prim;
  result.u = float(best.point.u);
  result.v = float(best.point.v);
  return result;
}

}  // namespace

// The answers for points[order[k] & 0xFFFFFFFF], k in [begin, end): the
// order of a Morton curve, each query seeded with the previous answer
// (neighbours on the curve are near each other, and so, mostly, are their
// answers; the seed changes no answer).
void answer_in_order(const bvh::WideBvh<kWidth>& tree, std::span<const Vec3f> points,
                     std::span<const std::uint64_t> order, std::size_t begin, std::size_t end,
                     std::span<ClosestPoint> out) {
  Nearest seed;
  constexpr std::size_t kAhead = 16;  // the points are read, and answered, out of memory order
  for (std::size_t k = begin; k < end; ++k) {
    if (k + kAhead < end) {
      const auto ahead = static_cast<std::uint32_t>(order[k + kAhead]);
      __builtin_prefetch(&points[ahead]);
      __builtin_prefetch(&out[ahead], 1);
    }
    const auto i = static_cast<std::uint32_t>(order[k]);  // the index below the code
    if (!is_finite(points[i])) {
      out[i] = no_point();
      continue;
    }
    const Nearest best = nearest_triangle(tree, points[i], seed);
    out[i] = answer_of(best);
    if (best.found()) seed = best;
  }
}

ClosestPoint answer_one(const bvh::WideBvh<kWidth>& tree, Vec3f point) {
  if (tree.empty() || !is_finite(point)) return no_point();
  return answer_of(nearest_triangle(tree, point, Nearest{}));
}
