// Spatial-split BVH builder (Stich, Friedrich and Dietrich 2009); see the
// header for the algorithm.
#include "rtaccel/bvh/spatial_split_builder.hpp"

#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "build_input.hpp"
#include "spatial_split_binning.hpp"
#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

using sbvh::exact_half_area;
using sbvh::intersection;
using sbvh::kMaxBins;
using sbvh::Reference;
using sbvh::References;
using sbvh::SpatialSplit;

constexpr float kInfinity = std::numeric_limits<float>::infinity();
// Spatial splits are only tried where the object split's children
// overlap by more than alpha of the root's surface area. 1e-5 is the paper's
// choice for restricting split attempts: nearly every node of a tree is tested near the top, almost none of
// the small ones deep down.
constexpr double kOverlapAlpha = 1e-5;
// Nodes with at least this many references build their two subtrees as
// concurrent tasks; smaller ones are not worth a task.
constexpr std::size_t kParallelReferences = 4096;

// Maps a centroid coordinate to its bin along one axis: the same mapping as
// BinnedSahBuilder's (halved before the subtraction so that centroids spread
// over more than FLT_MAX still give a finite bin), so that with no spatial
// splits both builders make the same tree.
struct AxisBinning {
  float origin = 0, scale = 0;
  unsigned bins = 0;
  unsigned bin_of(float coordinate) const {
    const float k = (coordinate * 0.5f - origin * 0.5f) * scale;
    return std::min(bins - 1, static_cast<unsigned>(k));
  }
};

struct ObjectSplit {
  int axis = -1;
  unsigned bin = 0;  // references whose centroid falls in bins [0, bin) go left
  float cost = kInfinity;
  Aabb left, right;
  AxisBinning binning;
};

// A built subtree with node indices local to it (its root is nodes[0]) and
// leaf ranges local to its triangle_ids: what a concurrent task returns.
struct Subtree {
  std::vector<Bvh2Node> nodes;
  std::vector<std::uint32_t> triangle_ids;
};

// Appends `part` to `whole` with its root stored at whole.nodes[slot]. The
// serial build appends nodes and leaf ids in this same order, so a tree does
// not depend on which subtrees were built concurrently.
void splice(Subtree&& part, Subtree& whole, std::uint32_t slot) {
  const auto node_base = static_cast<std::uint32_t>(whole.nodes.size()) - 1;  // part's index 1 lands here + 1
  const auto leaf_base = static_cast<std::uint32_t>(whole.triangle_ids.size());
  for (Bvh2Node& node : part.nodes) node.first_index += node.is_leaf() ? leaf_base : node_base;
  whole.nodes[slot] = part.nodes[0];
  whole.nodes.insert(whole.nodes.end(), part.nodes.begin() + 1, part.nodes.end());
  whole.triangle_ids.insert(whole.triangle_ids.end(), part.triangle_ids.begin(), part.triangle_ids.end());
}

class SpatialSplitBuild {
 public:
  SpatialSplitBuild(std::span<const TriangleVertices> triangles, const BuildOptions& options, double root_area,
                    bool concurrent)
      : splitter_(triangles, options),
        bins_(options.sah_bins),
        traversal_cost_(options.sah_traversal_cost),
        triangle_cost_(options.sah_triangle_cost),
        max_leaf_size_(options.sah_max_leaf_size),
        max_depth_(options.max_depth),
        min_overlap_area_(kOverlapAlpha * root_area),
        concurrent_(concurrent) {}

  // Builds the subtree of `references` into out.nodes[node]. `budget` is how
  // many references this subtree may add by spatial splits.
  void build(References references, unsigned depth, std::size_t budget, Subtree& out, std::uint32_t node) const {
    Aabb bounds;
    for (const Reference& reference : references) bounds.extend(reference.bounds);
    const Aabb stored = padded_node_bounds(bounds);
    out.nodes[node].bounds_min = stored.min;
    out.nodes[node].bounds_max = stored.max;

    References left, right;
    std::size_t left_budget = 0, right_budget = 0;
    if (depth >= max_depth_ || references.size() <= 1 ||
        !split(references, bounds, budget, left, right, left_budget, right_budget)) {
      out.nodes[node].first_index = static_cast<std::uint32_t>(out.triangle_ids.size());
      out.nodes[node].triangle_count = static_cast<std::uint32_t>(references.size());
      for (const Reference& reference : references) out.triangle_ids.push_back(reference.triangle_id);
      return;
    }
    const std::size_t size = references.size();
    References().swap(references);  // the children own their references now

    const auto first_child = static_cast<std::uint32_t>(out.nodes.size());
    out.nodes[node].first_index = first_child;
    out.nodes[node].triangle_count = 0;
    out.nodes.emplace_back();
    out.nodes.emplace_back();
    if (concurrent_ && size >= kParallelReferences) {
      Subtree left_tree, right_tree;
      left_tree.nodes.emplace_back();
      right_tree.nodes.emplace_back();
      tbb::parallel_invoke([&] { build(std::move(left), depth + 1, left_budget, left_tree, 0); },
                           [&] { build(std::move(right), depth + 1, right_budget, right_tree, 0); });
      splice(std::move(left_tree), out, first_child);
      splice(std::move(right_tree), out, first_child + 1);
    } else {
      build(std::move(left), depth + 1, left_budget, out, first_child);
      build(std::move(right), depth + 1, right_budget, out, first_child + 1);
    }
  }

 private:
  // Chooses the cheapest of object split, spatial split and leaf; on a split
  // fills the children's references and budgets and returns true.
  bool split(References& references, const Aabb& bounds, std::size_t budget, References& left, References& right,
             std::size_t& left_budget, std::size_t& right_budget) const {
    const std::size_t size = references.size();
    const ObjectSplit object = find_object_split(references, bounds);
    SpatialSplit spatial;
    if (budget > 0) {
      const Aabb overlap = intersection(object.left, object.right);
      if (object.axis < 0 || exact_half_area(overlap) > min_overlap_area_)
        spatial = splitter_.find(references, bounds, budget);
    }
    const float leaf_cost = triangle_cost_ * float(size);
    const bool must_split = size > max_leaf_size_;
    if (!must_split && !(std::min(object.cost, spatial.cost) < leaf_cost)) return false;

    std::size_t used = 0;  // references added by a spatial split
    if (spatial.axis >= 0 && spatial.cost < object.cost &&
        splitter_.partition(references, spatial, left, right)) {
      used = left.size() + right.size() - size;
    } else if (object.axis >= 0) {
      if (!must_split && !(object.cost < leaf_cost)) return false;  // the spatial split was the cheaper one
      const auto goes_left = [&](const Reference& reference) {
        return object.binning.bin_of(reference.centroid()[object.axis]) < object.bin;
      };
      const auto middle =
          references.begin() + std::ptrdiff_t(partition_branch_free(std::span<Reference>(references), goes_left));
      left.assign(references.begin(), middle);
      right.assign(middle, references.end());
    } else {
      // Centroids coincide and no spatial split helps: halve by index so that
      // the leaf-size bound still holds (and a million coincident triangles
      // still build in O(n log n)), as BinnedSahBuilder does.
      if (!must_split) return false;
      left.assign(references.begin(), references.begin() + std::ptrdiff_t(size / 2));
      right.assign(references.begin() + std::ptrdiff_t(size / 2), references.end());
    }
    // The rest of the budget goes to the children in proportion to their
    // references. Unlike the paper's single global counter, which the
    // subtrees built first would drain, this does not depend on build order
    // (and so not on the thread count).
    const std::size_t rest = budget - used;
    left_budget = std::size_t(double(rest) * double(left.size()) / double(left.size() + right.size()));
    left_budget = std::min(left_budget, rest);
    right_budget = rest - left_budget;
    return true;
  }

  // The binned object split (Wald 2007), computed exactly as BinnedSahBuilder
  // computes it, also keeping the two children's boxes for the overlap test.
  ObjectSplit find_object_split(const References& references, const Aabb& node_bounds) const {
    Aabb centroids;
    for (const Reference& reference : references) centroids.extend(reference.centroid());
    ObjectSplit best;
    for (int axis = 0; axis < 3; ++axis) {
      const float extent = centroids.max[axis] * 0.5f - centroids.min[axis] * 0.5f;  // half the extent
      const float scale = float(bins_) / extent;
      if (!(extent > 0.0f) || !std::isfinite(scale)) continue;  // no boundary separates the centroids
      const AxisBinning binning{centroids.min[axis], scale, bins_};
      std::array<Aabb, kMaxBins> bin_bounds{};
      std::array<std::size_t, kMaxBins> bin_counts{};
      for (const Reference& reference : references) {
        const unsigned bin = binning.bin_of(reference.centroid()[axis]);
        bin_bounds[bin].extend(reference.bounds);
        ++bin_counts[bin];
      }
      // Right to left: area * count of everything right of each boundary.
      std::array<float, kMaxBins> right_cost{};
      std::array<Aabb, kMaxBins> right_bounds{};
      Aabb right_box;
      std::size_t right_count = 0;
      for (unsigned i = bins_ - 1; i > 0; --i) {
        right_box.extend(bin_bounds[i]);
        right_count += bin_counts[i];
        right_cost[i] = right_box.half_area() * float(right_count);
        right_bounds[i] = right_box;
      }
      const float inverse_node_area = 1.0f / node_bounds.half_area();
      Aabb left_box;
      std::size_t left_count = 0;
      for (unsigned boundary = 1; boundary < bins_; ++boundary) {
        left_box.extend(bin_bounds[boundary - 1]);
        left_count += bin_counts[boundary - 1];
        if (left_count == 0 || left_count == references.size()) continue;
        const float cost = traversal_cost_ + triangle_cost_ * inverse_node_area *
                                                 (left_box.half_area() * float(left_count) + right_cost[boundary]);
        if (cost < best.cost) best = {axis, boundary, cost, left_box, right_bounds[boundary], binning};
      }
    }
    return best;
  }

  sbvh::SpatialSplitter splitter_;
  unsigned bins_;
  float traversal_cost_, triangle_cost_;
  std::size_t max_leaf_size_;
  unsigned max_depth_;
  double min_overlap_area_;
  bool concurrent_;
};

}  // namespace

Bvh2 SpatialSplitBuilder::build(const TriangleMesh& mesh) const {
  Bvh2 bvh;
  References references;
  {
    const std::vector<BuildPrimitive> primitives = make_build_primitives(mesh);
    references.reserve(primitives.size());
    for (const BuildPrimitive& primitive : primitives) references.push_back({primitive.bounds, primitive.triangle_id});
  }
  if (references.empty()) return bvh;
  Aabb root_bounds;
  for (const Reference& reference : references) root_bounds.extend(reference.bounds);
  // At most budget * triangles extra references over the whole tree.
  const auto budget =
      static_cast<std::size_t>(double(options_.spatial_split_budget) * double(references.size()));

  // The vertices by triangle id, for clipping without the index lookup.
  std::vector<TriangleVertices> triangles(mesh.triangle_count());
  for (const Reference& reference : references) triangles[reference.triangle_id] = mesh.vertices(reference.triangle_id);

  const bool concurrent = options_.threads != 1;
  const SpatialSplitBuild builder(triangles, options_, exact_half_area(root_bounds), concurrent);
  Subtree tree;
  tree.nodes.reserve(2 * references.size());
  tree.nodes.emplace_back();
  if (concurrent) {
    tbb::task_arena arena(options_.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(options_.threads));
    arena.execute([&] { builder.build(std::move(references), 0, budget, tree, 0); });
  } else {
    builder.build(std::move(references), 0, budget, tree, 0);
  }

  bvh.nodes = std::move(tree.nodes);
  bvh.triangle_ids = std::move(tree.triangle_ids);
  bvh.triangles.resize(bvh.triangle_ids.size());
  for (std::size_t i = 0; i < bvh.triangle_ids.size(); ++i) bvh.triangles[i] = triangles[bvh.triangle_ids[i]];
  return bvh;
}

}  // namespace rtaccel::bvh
