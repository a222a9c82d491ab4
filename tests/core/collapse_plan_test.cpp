// The BVH2 -> wide collapse chooses the wide tree of least SAH cost: checked
// against an exhaustive search over every way to collapse small trees, with
// the cost of the tree the collapse wrote (its walk, not the plan's sums).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/morton_builder.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "bvh/wide_shape.hpp"

namespace rtaccel {
namespace {

// The least wide-SAH cost of every collapse of a BVH2, by enumerating, for
// each node that becomes a wide node, every set of at most Width
// descendants that covers its subtree (a cut), and for each node that may
// become one leaf (a subtree of at most two packs) both choices. A subtree
// of at most one pack, or a BVH2 leaf, is always one leaf.
class ExhaustiveCollapse {
 public:
  ExhaustiveCollapse(const bvh::Bvh2& binary, int width, double traversal_cost, double triangle_cost)
      : binary_(binary), width_(width), traversal_cost_(traversal_cost), triangle_cost_(triangle_cost) {
    triangles_.resize(binary.nodes.size());
    for (std::size_t i = binary.nodes.size(); i-- > 0;) {
      const bvh::Bvh2Node& node = binary.nodes[i];
      triangles_[i] = node.is_leaf() ? node.triangle_count
                                     : triangles_[node.first_index] + triangles_[node.first_index + 1];
    }
  }

  // The whole tree's cost, normalised by the root box's area as
  // wide_sah_cost does: the root is always a wide node.
  double sah_cost(const Aabb& root_box) const {
    const double root_area = root_box.half_area();
    double below;
    if (is_atom(0)) {
      below = leaf_cost(0);
    } else {
      below = best_cut(0);
      if (may_be_leaf(0)) below = std::min(below, leaf_cost(0));
    }
    return (root_area * traversal_cost_ + below) / root_area;
  }

 private:
  bool is_atom(std::uint32_t node) const {
    return binary_.nodes[node].is_leaf() || triangles_[node] <= std::uint32_t(bvh::kPackWidth);
  }
  bool may_be_leaf(std::uint32_t node) const { return triangles_[node] <= 2u * bvh::kPackWidth; }
  double area(std::uint32_t node) const { return binary_.nodes[node].bounds().half_area(); }
  double leaf_cost(std::uint32_t node) const {
    const std::uint32_t packs = (triangles_[node] + bvh::kPackWidth - 1) / bvh::kPackWidth;
    return area(node) * triangle_cost_ * double(packs * bvh::kPackWidth);
  }

  // Every cut of the subtree of `node` with at most `limit` members.
  void cuts(std::uint32_t node, int limit, std::vector<std::vector<std::uint32_t>>& out) const {
    out.push_back({node});
    if (is_atom(node) || limit < 2) return;
    std::vector<std::vector<std::uint32_t>> left, right;
    cuts(binary_.nodes[node].first_index, limit - 1, left);
    cuts(binary_.nodes[node].first_index + 1, limit - 1, right);
    for (const auto& l : left)
      for (const auto& r : right) {
        if (int(l.size() + r.size()) > limit) continue;
        std::vector<std::uint32_t> both = l;
        both.insert(both.end(), r.begin(), r.end());
        out.push_back(both);
      }
  }

  // The least cost of the children of inner node `node` made a wide node.
  double best_cut(std::uint32_t node) const {
    std::vector<std::vector<std::uint32_t>> left, right;
    cuts(binary_.nodes[node].first_index, width_ - 1, left);
    cuts(binary_.nodes[node].first_index + 1, width_ - 1, right);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& l : left)
      for (const auto& r : right) {
        if (int(l.size() + r.size()) > width_) continue;
        double cost = 0;
        for (const std::uint32_t child : l) cost += as_child(child);
        for (const std::uint32_t child : r) cost += as_child(child);
        best = std::min(best, cost);
      }
    return best;
  }

  // The least cost of `node` as one child of a wide node.
  double as_child(std::uint32_t node) const {
    if (const auto known = memo_.find(node); known != memo_.end()) return known->second;
    double cost;
    if (is_atom(node)) {
      cost = leaf_cost(node);
    } else {
      cost = area(node) * traversal_cost_ + best_cut(node);
      if (may_be_leaf(node)) cost = std::min(cost, leaf_cost(node));
    }
    memo_[node] = cost;
    return cost;
  }

  const bvh::Bvh2& binary_;
  int width_;
  double traversal_cost_, triangle_cost_;
  std::vector<std::uint32_t> triangles_;
  mutable std::map<std::uint32_t, double> memo_;
};

template <int Width>
void expect_least_cost(const bvh::Bvh2& binary, float traversal_cost, float triangle_cost, const std::string& what) {
  bvh::WideShape shape;
  const bvh::WideBvh<Width> wide =
      bvh::collapse_to_wide<Width>(binary, bvh::WideLeaves::vertex_packs, traversal_cost, triangle_cost, shape);
  const double built = bvh::wide_sah_cost(wide, traversal_cost, triangle_cost);
  const double least = ExhaustiveCollapse(binary, Width, traversal_cost, triangle_cost).sah_cost(wide.bounds());
  // The plan weighs its choices in float, the search in double: near-ties
  // may go either way by a rounding error.
  EXPECT_NEAR(built, least, 1e-5 * least) << what;
}

TEST(WideCollapsePlan, CostIsTheLeastOfEveryCollapse) {
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  for (const std::size_t count : {5u, 8u, 9u, 40u, 90u}) {
    meshes.emplace_back("uniform " + std::to_string(count), gen::uniform_triangles(count, count));
    meshes.emplace_back("clustered " + std::to_string(count), gen::clustered_triangles(count, count + 1));
  }
  for (const auto& [name, mesh] : meshes) {
    for (const float traversal_cost : {1.0f, 0.3f, 3.0f}) {
      BuildOptions options;
      options.sah_traversal_cost = traversal_cost;
      options.sah_triangle_cost = 0.7f;
      const std::string what = name + " traversal cost " + std::to_string(traversal_cost);
      // The default's BVH2 (leaves costed in packs), a binary SAH tree
      // (leaves of 1-8 triangles) and a Morton tree (leaves of up to 8).
      for (const auto& [builder, binary] :
           {std::pair{std::string("sah packs"), bvh::BinnedSahBuilder(options, bvh::kPackWidth).build(mesh)},
            std::pair{std::string("sah"), bvh::BinnedSahBuilder(options).build(mesh)},
            std::pair{std::string("morton"), bvh::MortonBuilder(options, 2 * bvh::kPackWidth).build(mesh)}}) {
        expect_least_cost<4>(binary, traversal_cost, 0.7f, "bvh4 " + builder + " " + what);
        expect_least_cost<8>(binary, traversal_cost, 0.7f, "bvh8 " + builder + " " + what);
      }
    }
  }
}

// A tree large enough to be planned on several threads gives the same wide
// tree, block for block, as on one.
TEST(WideCollapsePlan, SameTreeForEveryThreadCount) {
  const TriangleMesh mesh = gen::clustered_triangles(40000, 7);
  const bvh::Bvh2 binary = bvh::BinnedSahBuilder(BuildOptions{}, bvh::kPackWidth).build(mesh);
  ASSERT_GT(binary.nodes.size(), 4u * 4096u) << "the mesh no longer exercises the parallel plan";
  // The threaded collapses first: memory a serial plan freed would hold its
  // answers for any node the threaded one failed to plan.
  std::vector<bvh::WideBvh<8>> threaded;
  std::vector<bvh::WideShape> shapes(2);
  for (const unsigned threads : {2u, 0u})
    threaded.push_back(bvh::collapse_to_wide<8>(binary, bvh::WideLeaves::vertex_packs, 1.0f, 1.0f,
                                                shapes[threaded.size()], threads));
  bvh::WideShape serial_shape;
  const auto serial = bvh::collapse_to_wide<8>(binary, bvh::WideLeaves::vertex_packs, 1.0f, 1.0f, serial_shape, 1);
  for (std::size_t i = 0; i < threaded.size(); ++i) {
    const bvh::WideBvh<8>& wide = threaded[i];
    ASSERT_EQ(wide.blocks.size(), serial.blocks.size()) << i;
    EXPECT_EQ(std::memcmp(wide.blocks.data(), serial.blocks.data(), wide.blocks.size() * sizeof(wide.blocks[0])), 0)
        << i;
    EXPECT_EQ(shapes[i].sah_cost, serial_shape.sah_cost) << i;
  }
}

}  // namespace
}  // namespace rtaccel
