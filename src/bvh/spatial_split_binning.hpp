// The spatial splits of SpatialSplitBuilder (Stich, Friedrich and Dietrich
// 2009): binning references into slabs with their clipped triangles, and
// splitting them at the chosen plane. Internal to the library.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/spatial_split_builder.hpp"

namespace rtaccel::bvh::sbvh {

inline constexpr unsigned kMaxBins = 64;

// A triangle prepared for clipping against many planes along one axis; the
// implementation of clip_triangle_to_slab and triangle_plane_section (see
// spatial_split_builder.hpp for what they promise). The part of a triangle
// inside a slab is a convex polygon whose corners are the triangle's vertices
// inside the slab and the points where its edges cross the slab's planes.
// The vertices are exact floats, and a crossing's coordinate on the split
// axis is the plane itself; its other two coordinates are computed in double,
// bracketed by an error bound and rounded outward to float, so the box holds
// the exact polygon: a ray that hits the triangle just beside a split plane
// finds the point inside one of the two children's boxes.
class TriangleSweep {
 public:
  TriangleSweep(const TriangleVertices& triangle, int axis);
  Aabb section(float plane) const;    // the triangle's section with the plane
  Aabb clip(float lo, float hi) const;  // the triangle's part within [lo, hi]

 private:
  struct Edge {
    Vec3f from, to;
    float low, high;        // the edge's range on the axis
    double inverse_span;    // 1 / (to - from) on the axis (0, and unused, if low == high)
  };
  Edge edges_[3];
  int axis_;
};

struct Reference {
  Aabb bounds;  // holds the part of the triangle this reference stands for
  std::uint32_t triangle_id;
  // As make_build_primitives computes a centroid: halved before adding.
  Vec3f centroid() const { return bounds.min * 0.5f + bounds.max * 0.5f; }
};
using References = std::vector<Reference>;

inline Aabb intersection(const Aabb& a, const Aabb& b) { return {max(a.min, b.min), min(a.max, b.max)}; }

// Half the surface area in double, from double extents: finite for any
// float box (a float extent can overflow for a box spanning +-FLT_MAX).
inline double exact_half_area(const Aabb& box) {
  if (box.is_empty()) return 0.0;
  const double x = double(box.max.x) - box.min.x, y = double(box.max.y) - box.min.y,
               z = double(box.max.z) - box.min.z;
  return x * y + y * z + z * x;
}


// Split planes along one axis of a node's box, strictly inside it and
// strictly increasing; bin k lies between planes[k - 1] and planes[k].
struct SlabPlanes {
  std::array<float, kMaxBins - 1> planes{};
  unsigned count = 0;
  double origin = 0, inverse_width = 0;  // a first guess at a coordinate's bin
  unsigned bins() const { return count + 1; }
  unsigned guess(float coordinate) const {
    const double k = (double(coordinate) - origin) * inverse_width;
    return k <= 0 ? 0u : (k >= double(count) ? count : unsigned(k));
  }
  // The bin holding a box's lower bound (the number of planes <= it): a box
  // starting on a plane lies right of it.
  unsigned first_bin(float lower) const {
    unsigned k = guess(lower);
    while (k < count && planes[k] <= lower) ++k;
    while (k > 0 && planes[k - 1] > lower) --k;
    return k;
  }
  // The bin holding a box's upper bound (the number of planes < it, at least
  // `first`): a box ending on a plane lies left of it.
  unsigned last_bin(float upper, unsigned first) const {
    unsigned k = guess(upper);
    while (k < count && planes[k] < upper) ++k;
    while (k > 0 && planes[k - 1] >= upper) --k;
    return std::max(first, k);
  }
};

struct SpatialSplit {
  int axis = -1;
  unsigned plane = 0;  // index into planes: bins [0, plane] go left
  float cost = std::numeric_limits<float>::infinity();
  SlabPlanes planes;
  Aabb left, right;
  std::size_t left_count = 0, right_count = 0;
};

class SpatialSplitter {
 public:
  // `triangles` by triangle id; uses sah_bins and the SAH cost constants.
  SpatialSplitter(std::span<const TriangleVertices> triangles, const BuildOptions& options)
      : triangles_(triangles),
        bins_(options.sah_bins),
        traversal_cost_(options.sah_traversal_cost),
        triangle_cost_(options.sah_triangle_cost) {}

  // The cheapest spatial split whose duplicates fit `budget` (axis -1: none).
  SpatialSplit find(const References& references, const Aabb& bounds, std::size_t budget) const;
  // Splits the references at `split`; false (and both sides empty) if one
  // side would be empty.
  bool partition(const References& references, const SpatialSplit& split, References& left,
                 References& right) const;

 private:
  Aabb clipped(const Reference& reference, int axis, float lo, float hi) const;

  std::span<const TriangleVertices> triangles_;
  unsigned bins_;
  float traversal_cost_, triangle_cost_;
};

}  // namespace rtaccel::bvh::sbvh
