#include "rtaccel/bvh/binned_sah_builder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "rtaccel/bvh/top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

constexpr unsigned kMaxBins = 64;

struct Bin {
  Aabb bounds;
  std::size_t count = 0;
};

struct SahSplit {
  int axis = -1;
  unsigned bin = 0;  // primitives in bins [0, bin) go left
  float cost = std::numeric_limits<float>::infinity();
};

// Maps a centroid coordinate to its bin along one axis.
struct AxisBinning {
  // Halved before the subtraction, so that centroids spread over more than
  // FLT_MAX (near -FLT_MAX and +FLT_MAX) still give a finite k.
  float origin = 0, scale = 0;  // bin = floor((c / 2 - origin / 2) * scale), clamped
  unsigned bins = 0;
  unsigned bin_of(float coordinate) const {
    const float k = (coordinate * 0.5f - origin * 0.5f) * scale;
    // k is finite and >= 0 (coordinate >= origin, scale finite); clamp the top.
    return std::min(bins - 1, static_cast<unsigned>(k));
  }
};

class SahSplitPolicy {
 public:
  explicit SahSplitPolicy(const BuildOptions& options)
      : bins_(options.sah_bins),
        traversal_cost_(options.sah_traversal_cost),
        triangle_cost_(options.sah_triangle_cost),
        max_leaf_size_(options.sah_max_leaf_size) {}

  std::optional<std::size_t> operator()(std::span<BuildPrimitive> primitives, const Aabb& node_bounds) const {
    const Aabb centroids = centroid_bounds(primitives);
    SahSplit best;
    std::array<AxisBinning, 3> binning{};
    for (int axis = 0; axis < 3; ++axis) {
      const float extent = centroids.max[axis] * 0.5f - centroids.min[axis] * 0.5f;  // half the extent
      const float scale = float(bins_) / extent;
      // All centroids at one coordinate (or too close to tell apart): no split on this axis.
      if (!(extent > 0.0f) || !std::isfinite(scale)) continue;
      binning[axis] = {centroids.min[axis], scale, bins_};
      evaluate_axis(primitives, axis, binning[axis], node_bounds, best);
    }

    const float leaf_cost = triangle_cost_ * float(primitives.size());
    const bool must_split = primitives.size() > max_leaf_size_;
    if (best.axis < 0) {
      // Centroids coincide: no bin boundary separates them. Halve by index so
      // that the leaf-size bound still holds (and a million coincident
      // triangles still build in O(n log n)).
      if (!must_split) return std::nullopt;
      return primitives.size() / 2;
    }
    if (!must_split && !(best.cost < leaf_cost)) return std::nullopt;

    const AxisBinning& axis_binning = binning[best.axis];
    const int axis = best.axis;
    const unsigned split_bin = best.bin;
    auto middle = std::partition(primitives.begin(), primitives.end(), [&](const BuildPrimitive& primitive) {
      return axis_binning.bin_of(primitive.centroid[axis]) < split_bin;
    });
    return static_cast<std::size_t>(middle - primitives.begin());
  }

 private:
  void evaluate_axis(std::span<const BuildPrimitive> primitives, int axis, const AxisBinning& binning,
                     const Aabb& node_bounds, SahSplit& best) const {
    std::array<Bin, kMaxBins> bins{};
    for (const BuildPrimitive& primitive : primitives) {
      Bin& bin = bins[binning.bin_of(primitive.centroid[axis])];
      bin.bounds.extend(primitive.bounds);
      ++bin.count;
    }
    // Sweep from the right, storing area * count of everything right of each
    // boundary; then sweep from the left evaluating every boundary.
    std::array<float, kMaxBins> right_cost{};
    Aabb right_bounds;
    std::size_t right_count = 0;
    for (unsigned i = bins_ - 1; i > 0; --i) {
      right_bounds.extend(bins[i].bounds);
      right_count += bins[i].count;
      right_cost[i] = right_bounds.half_area() * float(right_count);
    }
    const float inverse_node_area = 1.0f / node_bounds.half_area();
    Aabb left_bounds;
    std::size_t left_count = 0;
    for (unsigned boundary = 1; boundary < bins_; ++boundary) {
      left_bounds.extend(bins[boundary - 1].bounds);
      left_count += bins[boundary - 1].count;
      if (left_count == 0 || left_count == primitives.size()) continue;
      const float cost = traversal_cost_ + triangle_cost_ * inverse_node_area *
                                               (left_bounds.half_area() * float(left_count) + right_cost[boundary]);
      if (cost < best.cost) best = {axis, boundary, cost};
    }
  }

  unsigned bins_;
  float traversal_cost_, triangle_cost_;
  std::size_t max_leaf_size_;
};

}  // namespace

Bvh2 BinnedSahBuilder::build(const TriangleMesh& mesh) const {
  return build_top_down(mesh, options_.max_depth, SahSplitPolicy(options_));
}

}  // namespace rtaccel::bvh
