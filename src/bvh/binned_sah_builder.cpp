#include "rtaccel/bvh/binned_sah_builder.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

constexpr unsigned kMaxBins = 64;

// Four floats in one register (GCC/Clang vector extensions: SSE on x86-64,
// NEON on ARM, scalar code elsewhere). A bin's box is two of them, lanes
// x, y, z and one unused; the same min and max per lane as Aabb::extend.
using Lanes = float __attribute__((vector_size(16)));
using IntLanes = std::int32_t __attribute__((vector_size(16)));

inline Lanes lanes_min(Lanes a, Lanes b) { return b < a ? b : a; }
inline Lanes lanes_max(Lanes a, Lanes b) { return a < b ? b : a; }
// Four floats starting at a member of a primitive: a box corner and the
// next member in the unused lane (it never reaches a result: bounds.max is
// followed by the zero member, bounds.min by max.x). Read through memcpy of
// the primitive's bytes: it is trivially copyable and the 16 bytes stay
// inside it.
inline Lanes load_lanes(const BuildPrimitive& primitive, std::size_t offset) {
  Lanes lanes;
  std::memcpy(&lanes, reinterpret_cast<const unsigned char*>(&primitive) + offset, sizeof(lanes));
  return lanes;
}
constexpr std::size_t kMinOffset = offsetof(BuildPrimitive, bounds) + offsetof(Aabb, min);
constexpr std::size_t kMaxOffset = offsetof(BuildPrimitive, bounds) + offsetof(Aabb, max);
static_assert(kMinOffset + 16 <= sizeof(BuildPrimitive) && kMaxOffset + 16 <= sizeof(BuildPrimitive));
static_assert(offsetof(BuildPrimitive, zero) == kMaxOffset + 12, "the lane after max.z is the zero member");
// The centroid, lane by lane the same float operations as
// BuildPrimitive::centroid().
inline Lanes centroid_lanes(Lanes min, Lanes max) { return min * 0.5f + max * 0.5f; }

struct Bin {
  Lanes min, max;
  Aabb bounds() const { return {{min[0], min[1], min[2]}, {max[0], max[1], max[2]}}; }
};

// Maps a centroid to its bin on each axis. Halved before the subtraction, so
// that centroids spread over more than FLT_MAX (near -FLT_MAX and +FLT_MAX)
// still give a finite k: bin = floor((c / 2 - origin / 2) * scale), clamped.
struct Binning {
  Lanes half_origin{}, scale{};  // scale 0: the axis cannot split, all in bin 0
  std::array<bool, 3> splittable{};
  unsigned bins = 0;

  unsigned bin_of(int axis, float coordinate) const {
    const float k = (coordinate * 0.5f - half_origin[axis]) * scale[axis];
    // k is finite and >= 0 (coordinate >= origin, scale finite); clamp the top.
    return std::min(bins - 1, static_cast<unsigned>(k));
  }
  // bin_of on all three axes at once, the same float operations lane by
  // lane (k < 2^31, so the signed conversion equals the unsigned one).
  IntLanes bins_of(Lanes centroid) const {
    const Lanes k = (centroid * 0.5f - half_origin) * scale;
    const IntLanes bin = __builtin_convertvector(k, IntLanes);
    const IntLanes top = IntLanes{} + std::int32_t(bins - 1);
    return bin < top ? bin : top;
  }
};

// Half the surface area of a non-empty box held in lanes: the same
// operations in the same order as Aabb::half_area, so the same float.
inline float half_area(const Lanes& min, const Lanes& max) {
  const Lanes e = max - min;
  return e[0] * e[1] + e[1] * e[2] + e[2] * e[0];
}

// The bins of one node on all three axes, filled in one pass over its
// primitives. Counts and box unions are exact, so bins filled in chunks and
// merged equal the bins filled serially: the split is the same for every
// thread count. The node's bins are reset before they are filled, so that
// adding a primitive takes no branch: whether a bin is still empty is
// unpredictable in the small nodes that make up most of a tree, and a
// mispredicted branch there cost more than the reset. `occupied` marks the
// non-empty bins, which the evaluation and the merge visit.
struct NodeBins {
  std::array<std::array<Bin, kMaxBins>, 3> axis;
  std::array<std::array<std::uint32_t, kMaxBins>, 3> count;
  std::array<std::uint64_t, 3> occupied{};
  static_assert(kMaxBins <= 64, "one bit per bin");

  // Empties the first `bins` bins of each axis (the only ones a Binning of
  // that many bins fills).
  void reset(unsigned bins) {
    const Bin empty{Lanes{} + std::numeric_limits<float>::infinity(), Lanes{} - std::numeric_limits<float>::infinity()};
    for (int a = 0; a < 3; ++a) {
      std::fill_n(axis[a].begin(), bins, empty);
      std::fill_n(count[a].begin(), bins, 0u);
      occupied[a] = 0;
    }
  }
  // Adds primitives to bins reset for this binning.
  void add(std::span<const BuildPrimitive> primitives, const Binning& binning) {
    for (const BuildPrimitive& primitive : primitives) {
      const Lanes min = load_lanes(primitive, kMinOffset), max = load_lanes(primitive, kMaxOffset);
      const IntLanes bin = binning.bins_of(centroid_lanes(min, max));
      for (int a = 0; a < 3; ++a) {
        const auto index = static_cast<unsigned>(bin[a]);
        occupied[a] |= std::uint64_t{1} << index;
        Bin& target = axis[a][index];
        target.min = lanes_min(target.min, min);
        target.max = lanes_max(target.max, max);
        ++count[a][index];
      }
    }
  }
  void merge(const NodeBins& other) {
    for (int a = 0; a < 3; ++a)
      for (std::uint64_t rest = other.occupied[a]; rest != 0; rest &= rest - 1) {
        const auto index = static_cast<unsigned>(std::countr_zero(rest));
        const Bin& from = other.axis[a][index];
        if (occupied[a] & (std::uint64_t{1} << index)) {
          axis[a][index] = {lanes_min(axis[a][index].min, from.min), lanes_max(axis[a][index].max, from.max)};
          count[a][index] += other.count[a][index];
        } else {
          axis[a][index] = from;
          count[a][index] = other.count[a][index];
        }
        occupied[a] |= std::uint64_t{1} << index;
      }
  }
};

struct SahSplit {
  int axis = -1;
  unsigned bin = 0;  // primitives in bins [0, bin) go left
  float cost = std::numeric_limits<float>::infinity();
};

// A box of centroids in lanes (x, y, z and an unused fourth), grown with
// the same min and max per lane as Aabb::extend.
struct CentroidLanes {
  Lanes min = Lanes{} + std::numeric_limits<float>::infinity();
  Lanes max = Lanes{} - std::numeric_limits<float>::infinity();
  void extend(Lanes centroid) {
    min = lanes_min(min, centroid);
    max = lanes_max(max, centroid);
  }
  Aabb box() const { return {{min[0], min[1], min[2]}, {max[0], max[1], max[2]}}; }
};

inline Lanes centroid_of(const BuildPrimitive& primitive) {
  return centroid_lanes(load_lanes(primitive, kMinOffset), load_lanes(primitive, kMaxOffset));
}

// Partitions by goes_left(centroid lanes) (partition_branch_free) and
// returns the left size, gathering each side's centroid box on the way, each
// centroid computed once.
template <class GoesLeft>
std::size_t partition_primitives(std::span<BuildPrimitive> primitives, GoesLeft&& goes_left, Aabb& left_centroids,
                                 Aabb& right_centroids) {
  CentroidLanes left, right;
  const Lanes none = Lanes{} + std::numeric_limits<float>::infinity();
  const std::size_t left_count = partition_branch_free(primitives, [&](const BuildPrimitive& primitive) {
    const Lanes centroid = centroid_of(primitive);
    const bool goes = goes_left(centroid);
    // The centroid on its side, and +-infinity (no change) on the other.
    const IntLanes mask = IntLanes{} - std::int32_t(goes);
    left.min = lanes_min(left.min, mask ? centroid : none);
    left.max = lanes_max(left.max, mask ? centroid : -none);
    right.min = lanes_min(right.min, mask ? none : centroid);
    right.max = lanes_max(right.max, mask ? -none : centroid);
    return goes;
  });
  left_centroids = left.box();
  right_centroids = right.box();
  return left_count;
}

class SahSplitPolicy {
 public:
  SahSplitPolicy(const BuildOptions& options, unsigned leaf_block)
      : bins_(options.sah_bins),
        traversal_cost_(options.sah_traversal_cost),
        triangle_cost_(options.sah_triangle_cost),
        max_leaf_size_(options.sah_max_leaf_size),
        leaf_block_(leaf_block) {}

  std::optional<NodeSplit> operator()(std::span<BuildPrimitive> primitives, const NodeBounds& node,
                                      bool parallel) const {
    // One block tests a node this small whole: it stays a leaf, unbinned
    // (the wide collapse makes any subtree of one block's triangles a
    // single leaf, so its split would only be undone).
    if (primitives.size() <= leaf_block_ && primitives.size() <= max_leaf_size_) return std::nullopt;
    const Aabb& centroids = node.centroids;
    Binning binning;
    binning.bins = bins_;
    for (int axis = 0; axis < 3; ++axis) {
      const float extent = centroids.max[axis] * 0.5f - centroids.min[axis] * 0.5f;  // half the extent
      const float scale = float(bins_) / extent;
      // All centroids at one coordinate (or too close to tell apart): no split on this axis.
      if (!(extent > 0.0f) || !std::isfinite(scale)) continue;
      binning.half_origin[axis] = centroids.min[axis] * 0.5f;  // the others stay 0: k = 0
      binning.scale[axis] = scale;
      binning.splittable[axis] = true;
    }

    const bool must_split = primitives.size() > max_leaf_size_;
    if (!binning.splittable[0] && !binning.splittable[1] && !binning.splittable[2]) {
      // Centroids coincide: no bin boundary separates them. Halve by index so
      // that the leaf-size bound still holds (and a million coincident
      // triangles still build in O(n log n)).
      if (!must_split) return std::nullopt;
      return split_at(primitives, primitives.size() / 2, parallel);
    }

    NodeBins bins;
    fill_bins(primitives, binning, parallel, bins);
    SahSplit best;
    for (int axis = 0; axis < 3; ++axis)
      if (binning.splittable[axis]) evaluate_axis(bins, axis, node.bounds, best);

    if (best.axis < 0) {
      // No boundary has a finite cost (boxes of infinite area): halve as above.
      if (!must_split) return std::nullopt;
      return split_at(primitives, primitives.size() / 2, parallel);
    }
    const float leaf_cost = triangle_cost_ * float(tested(primitives.size()));
    if (!must_split && !(best.cost < leaf_cost)) return std::nullopt;

    NodeSplit split;
    const int axis = best.axis;
    const unsigned split_bin = best.bin;
    for (std::uint64_t rest = bins.occupied[axis]; rest != 0; rest &= rest - 1) {
      const auto index = static_cast<unsigned>(std::countr_zero(rest));
      (index < split_bin ? split.left : split.right).bounds.extend(bins.axis[axis][index].bounds());
    }
    split.middle = partition_primitives(
        primitives,
        [&](Lanes centroid) { return binning.bin_of(axis, centroid[axis]) < split_bin; },
        split.left.centroids, split.right.centroids);
    return split;
  }

 private:
  void fill_bins(std::span<const BuildPrimitive> primitives, const Binning& binning, bool parallel,
                 NodeBins& bins) const {
    if (!parallel || primitives.size() <= kParallelPassThreshold) {
      bins.reset(binning.bins);
      bins.add(primitives, binning);
      return;
    }
    // Value-initialised, then reset: chunked_reduce copies whole NodeBins,
    // the bins past binning.bins included.
    NodeBins empty{};
    empty.reset(binning.bins);
    bins = chunked_reduce(
        primitives.size(), kParallelChunk, empty,
        [&](NodeBins& part, std::size_t begin, std::size_t end) {
          part.add(primitives.subspan(begin, end - begin), binning);
        },
        [&](NodeBins& into, const NodeBins& part) { into.merge(part); });
  }

  // The SAH cost of every bin boundary on one axis (Wald 2007). Only the
  // boundaries just right of a non-empty bin are evaluated: a boundary right
  // of an empty bin has the same two sides as the one before it, so the same
  // cost bit for bit, and the first of equal costs wins anyway. Small nodes,
  // most of a tree, so cost O(their size), not O(bins).
  void evaluate_axis(const NodeBins& node_bins, int axis, const Aabb& node_bounds, SahSplit& best) const {
    const std::array<Bin, kMaxBins>& bins = node_bins.axis[axis];
    const std::array<std::uint32_t, kMaxBins>& counts = node_bins.count[axis];
    std::array<unsigned, kMaxBins> occupied;  // the non-empty bins, in order
    unsigned used = 0;
    for (std::uint64_t rest = node_bins.occupied[axis]; rest != 0; rest &= rest - 1)
      occupied[used++] = static_cast<unsigned>(std::countr_zero(rest));
    if (used < 2) return;  // every centroid in one bin: no boundary separates them
    // Sweep from the right, storing area * count of everything right of each
    // boundary; then sweep from the left evaluating every boundary. The boxes
    // grow from their first bin, as an empty Aabb extended by it would.
    std::array<float, kMaxBins> right_cost;  // [j]: of the bins from occupied[j] on
    Lanes right_min = bins[occupied[used - 1]].min, right_max = bins[occupied[used - 1]].max;
    std::size_t right_count = 0;
    for (unsigned j = used - 1; j > 0; --j) {
      right_min = lanes_min(right_min, bins[occupied[j]].min);
      right_max = lanes_max(right_max, bins[occupied[j]].max);
      right_count += counts[occupied[j]];
      right_cost[j] = half_area(right_min, right_max) * float(tested(right_count));
    }
    const float inverse_node_area = 1.0f / node_bounds.half_area();
    Lanes left_min = bins[occupied[0]].min, left_max = bins[occupied[0]].max;
    std::size_t left_count = 0;
    for (unsigned j = 0; j + 1 < used; ++j) {
      left_min = lanes_min(left_min, bins[occupied[j]].min);
      left_max = lanes_max(left_max, bins[occupied[j]].max);
      left_count += counts[occupied[j]];
      const float cost = traversal_cost_ + triangle_cost_ * inverse_node_area *
                                               (half_area(left_min, left_max) * float(tested(left_count)) +
                                                right_cost[j + 1]);
      if (cost < best.cost) best = {axis, occupied[j] + 1, cost};
    }
  }

  // Triangles a leaf of `count` costs to test: whole blocks of leaf_block_.
  std::size_t tested(std::size_t count) const { return (count + leaf_block_ - 1) / leaf_block_ * leaf_block_; }

  unsigned bins_;
  float traversal_cost_, triangle_cost_;
  std::size_t max_leaf_size_;
  std::size_t leaf_block_;
};

}  // namespace

Bvh2 BinnedSahBuilder::build(const TriangleMesh& mesh, LeafData leaf_data) const {
  return build_top_down(mesh, options_.max_depth, options_.threads, SahSplitPolicy(options_, leaf_block_), leaf_data);
}

std::vector<Bvh2Node> BinnedSahBuilder::build(std::span<const Aabb> boxes,
                                              std::vector<std::uint32_t>& leaf_order) const {
  return build_top_down(boxes, options_.max_depth, options_.threads, SahSplitPolicy(options_, leaf_block_), leaf_order);
}

}  // namespace rtaccel::bvh
