// Spatial splits for SpatialSplitBuilder: clipping a triangle to an
// axis-aligned slab, binning references with their clipped boxes (Stich,
// Friedrich and Dietrich 2009), and splitting at the chosen plane with
// reference unsplitting (§4.4).
#include "spatial_split_binning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace rtaccel::bvh {

namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

// A float no greater than x and one no less than x, without branches
// (the builder rounds hundreds of millions of crossings): round to nearest,
// after moving x outward by more than the float spacing near it (2^-22 of
// |x|: two ulps of a normal float, or 2^-148: two of a denormal one). The
// result lies up to three ulps out; x is within a little of a float
// coordinate, and an overflow to infinity is clamped by the caller.
float float_below(double x) { return static_cast<float>(x - (std::fabs(x) * 0x1p-22 + 0x1p-148)); }
float float_above(double x) { return static_cast<float>(x + (std::fabs(x) * 0x1p-22 + 0x1p-148)); }

}  // namespace

namespace sbvh {

TriangleSweep::TriangleSweep(const TriangleVertices& triangle, int axis) : axis_(axis) {
  const Vec3f vertices[3] = {triangle.v0, triangle.v1, triangle.v2};
  for (int i = 0; i < 3; ++i) {
    Edge& edge = edges_[i];
    edge.from = vertices[i];
    edge.to = vertices[(i + 1) % 3];
    edge.low = std::min(edge.from[axis], edge.to[axis]);
    edge.high = std::max(edge.from[axis], edge.to[axis]);
    edge.inverse_span = edge.low < edge.high ? 1.0 / (double(edge.to[axis]) - double(edge.from[axis])) : 0.0;
  }
}

// Each double operation errs by at most u = 2^-53 relative: the fraction t
// (in [0, 1] exactly) carries four such errors (difference, reciprocal,
// difference, product), the interpolation three more, each relative to at
// most |from| + |to|. 2^-49 (16 u) covers them with room to spare and is
// still some 2^-26 of a float ulp of |from| + |to|.
Aabb TriangleSweep::section(float plane) const {
  Aabb box;
  for (const Edge& edge : edges_) {
    if (edge.from[axis_] == plane) box.extend(edge.from);
    // Crossed strictly between the endpoints (an endpoint on the plane is
    // added as a vertex; an infinite plane is never crossed).
    if (!(edge.low < plane && plane < edge.high)) continue;
    const double t = (double(plane) - double(edge.from[axis_])) * edge.inverse_span;
    Vec3f low, high;
    low[axis_] = high[axis_] = plane;
    for (int other = 0; other < 3; ++other) {
      if (other == axis_) continue;
      const double from = edge.from[other], to = edge.to[other];
      const double value = from + t * (to - from);
      const double error = 0x1p-49 * (std::fabs(from) + std::fabs(to));
      // The exact point lies on the edge, so the edge's own range bounds it too.
      low[other] = std::max(float_below(value - error), std::min(edge.from[other], edge.to[other]));
      high[other] = std::min(float_above(value + error), std::max(edge.from[other], edge.to[other]));
    }
    box.extend(low);
    box.extend(high);
  }
  return box;
}

Aabb TriangleSweep::clip(float lo, float hi) const {
  Aabb box;
  for (const Edge& edge : edges_)
    if (edge.from[axis_] >= lo && edge.from[axis_] <= hi) box.extend(edge.from);
  box.extend(section(lo));
  box.extend(section(hi));
  return box;
}

}  // namespace sbvh

Aabb triangle_plane_section(const TriangleVertices& triangle, int axis, float plane) {
  return sbvh::TriangleSweep(triangle, axis).section(plane);
}

Aabb clip_triangle_to_slab(const TriangleVertices& triangle, int axis, float lo, float hi) {
  return sbvh::TriangleSweep(triangle, axis).clip(lo, hi);
}

namespace sbvh {

// The box of `reference`'s triangle within [lo, hi] on `axis`, within the
// reference's own box (which already bounds what earlier splits left of it).
Aabb SpatialSplitter::clipped(const Reference& reference, int axis, float lo, float hi) const {
  return intersection(TriangleSweep(triangles_[reference.triangle_id], axis).clip(lo, hi), reference.bounds);
}

// Equal-width bins over the node's box on each axis. Each reference enters
// the bin of its box's lower end, exits from that of its upper end, and adds
// the box of its clipped triangle to every bin it spans. A plane is a
// candidate only while its duplicates (references on both sides) fit the
// budget.
SpatialSplit SpatialSplitter::find(const References& references, const Aabb& bounds, std::size_t budget) const {
  SpatialSplit best;
  const float inverse_node_area = 1.0f / bounds.half_area();
  for (int axis = 0; axis < 3; ++axis) {
    SlabPlanes slabs;
    const double origin = bounds.min[axis], width = (double(bounds.max[axis]) - origin) / bins_;
    slabs.origin = origin;
    slabs.inverse_width = 1.0 / width;
    for (unsigned i = 1; i < bins_; ++i) {
      const auto plane = static_cast<float>(origin + width * i);
      if (plane > bounds.min[axis] && plane < bounds.max[axis] &&
          (slabs.count == 0 || plane > slabs.planes[slabs.count - 1]))
        slabs.planes[slabs.count++] = plane;
    }
    if (slabs.count == 0) continue;  // flat or too thin to split
    const unsigned bins = slabs.bins();
    // Counts first: they are cheap, and where no plane fits the budget (a
    // pile of identical triangles) the clipping below is skipped.
    std::array<std::size_t, kMaxBins> entries{}, exits{};
    for (const Reference& reference : references) {
      const unsigned first = slabs.first_bin(reference.bounds.min[axis]);
      ++entries[first];
      ++exits[slabs.last_bin(reference.bounds.max[axis], first)];
    }
    std::array<std::size_t, kMaxBins> right_counts{};
    for (unsigned i = bins - 1; i > 0; --i) right_counts[i - 1] = right_counts[i] + exits[i];
    const auto fits = [&](std::size_t left_count, std::size_t right_count) {
      return left_count > 0 && right_count > 0 && left_count + right_count - references.size() <= budget;
    };
    bool any_fits = false;
    std::size_t entered = 0;
    for (unsigned plane = 0; plane + 1 < bins; ++plane) {
      entered += entries[plane];
      any_fits = any_fits || fits(entered, right_counts[plane]);
    }
    if (!any_fits) continue;

    std::array<Aabb, kMaxBins> bin_bounds{}, parts;
    for (const Reference& reference : references) {
      const unsigned first = slabs.first_bin(reference.bounds.min[axis]);
      const unsigned last = slabs.last_bin(reference.bounds.max[axis], first);
      if (first == last) {
        bin_bounds[first].extend(reference.bounds);
        continue;
      }
      // The part in bin k is bounded by the vertices in it and the
      // sections with its two planes; each section serves both its bins.
      // The outer bins reach to infinity: the reference's box bounds them.
      const TriangleVertices& triangle = triangles_[reference.triangle_id];
      for (unsigned bin = first; bin <= last; ++bin) parts[bin] = Aabb();
      for (const Vec3f& vertex : {triangle.v0, triangle.v1, triangle.v2})
        parts[std::clamp(slabs.first_bin(vertex[axis]), first, last)].extend(vertex);
      const TriangleSweep sweep(triangle, axis);
      for (unsigned plane = first; plane < last; ++plane) {
        const Aabb section = sweep.section(slabs.planes[plane]);
        parts[plane].extend(section);
        parts[plane + 1].extend(section);
      }
      for (unsigned bin = first; bin <= last; ++bin)
        bin_bounds[bin].extend(intersection(parts[bin], reference.bounds));
    }
    std::array<Aabb, kMaxBins> right_bounds{};
    for (unsigned i = bins - 1; i > 0; --i) {
      right_bounds[i - 1] = right_bounds[i];
      right_bounds[i - 1].extend(bin_bounds[i]);
    }
    Aabb left_box;
    std::size_t left_count = 0;
    for (unsigned plane = 0; plane + 1 < bins; ++plane) {
      left_box.extend(bin_bounds[plane]);
      left_count += entries[plane];
      const std::size_t right_count = right_counts[plane];
      if (!fits(left_count, right_count)) continue;
      const float cost = traversal_cost_ + triangle_cost_ * inverse_node_area *
                                               (left_box.half_area() * float(left_count) +
                                                right_bounds[plane].half_area() * float(right_count));
      if (cost < best.cost) best = {axis, plane, cost, slabs, left_box, right_bounds[plane], left_count, right_count};
    }
  }
  return best;
}

// Splits the references at the chosen plane. A reference wholly on one side
// goes there; one that straddles is split in two clipped references, unless
// keeping it whole on one side is cheaper by the SAH (§4.4, reference
// unsplitting, judged with the binned children's boxes and counts). Fails
// (returns false) if a side ends up empty.
bool SpatialSplitter::partition(const References& references, const SpatialSplit& split, References& left,
                                References& right) const {
  const int axis = split.axis;
  const float plane = split.planes.planes[split.plane];
  Aabb left_box = split.left, right_box = split.right;
  double left_count = double(split.left_count), right_count = double(split.right_count);
  left.reserve(split.left_count);
  right.reserve(split.right_count);
  for (const Reference& reference : references) {
    const unsigned first = split.planes.first_bin(reference.bounds.min[axis]);
    const unsigned last = split.planes.last_bin(reference.bounds.max[axis], first);
    if (last <= split.plane) {
      left.push_back(reference);
      continue;
    }
    if (first > split.plane) {
      right.push_back(reference);
      continue;
    }
    const Reference left_part{clipped(reference, axis, -kInfinity, plane), reference.triangle_id};
    const Reference right_part{clipped(reference, axis, plane, kInfinity), reference.triangle_id};
    // A clipped box is conservative, so an empty one means the triangle
    // really has no part on that side (within the reference's box).
    if (left_part.bounds.is_empty() || right_part.bounds.is_empty()) {
      (left_part.bounds.is_empty() ? right : left).push_back(left_part.bounds.is_empty() ? right_part : left_part);
      continue;
    }
    Aabb whole_left = left_box, whole_right = right_box;
    whole_left.extend(reference.bounds);
    whole_right.extend(reference.bounds);
    const double left_area = exact_half_area(left_box), right_area = exact_half_area(right_box);
    const double split_cost = left_area * left_count + right_area * right_count;
    const double left_cost = exact_half_area(whole_left) * left_count + right_area * (right_count - 1);
    const double right_cost = left_area * (left_count - 1) + exact_half_area(whole_right) * right_count;
    if (left_cost < split_cost && left_cost <= right_cost && right_count > 1) {
      left.push_back(reference);
      left_box = whole_left;
      right_count -= 1;
    } else if (right_cost < split_cost && left_count > 1) {
      right.push_back(reference);
      right_box = whole_right;
      left_count -= 1;
    } else {
      left.push_back(left_part);
      right.push_back(right_part);
    }
  }
  if (!left.empty() && !right.empty()) return true;
  left.clear();
  right.clear();
  return false;
}

}  // namespace sbvh

}  // namespace rtaccel::bvh
