// Which BVH2 nodes become wide nodes, which become leaves, and which are
// skipped (their children pulled up into an ancestor's slots): the choice
// of least SAH cost, by dynamic programming over the BVH2, after Ylitie,
// Karras and Laine 2017 ("Efficient incoherent ray traversal on GPUs through
// compressed wide BVHs"), who convert a binary BVH to a wide one this way;
// here a leaf costs its whole packs. A greedy collapse that pulls up the
// child of largest area until the slots are full fills the top of the tree
// well but leaves many small nodes at the bottom, of two or three leaves
// each; the optimal choice packs those leaves into their parents' free
// slots where the saved traversal is worth it, so it gives a lower SAH cost
// and fewer nodes.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>

#include "huge_pages.hpp"
#include "top_down_builder.hpp"
#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"

namespace rtaccel::bvh {

template <int Width>
class WideCollapsePlan {
 public:
  // The costs are the wide SAH's (wide_sah_cost): traversal_cost per node
  // and triangle_cost per pack lane, each times the box's half area.
  // threads as BuildOptions::threads: a large tree's subtrees are planned
  // concurrently, with the same result.
  WideCollapsePlan(const Bvh2& binary, float traversal_cost, float triangle_cost, unsigned threads = 1)
      : binary_(binary), traversal_cost_(traversal_cost), triangle_cost_(triangle_cost) {
    const std::size_t n = binary.nodes.size();
    if (n == 0) return;
    // Left uninitialised (every entry is written before it is read), so
    // that its pages are first touched by the threads that plan them.
    nodes_.reset(new PlannedNode[n]);
    advise_huge_pages(nodes_.get(), n * sizeof(PlannedNode));
    if (threads == 1 || n <= 2 * kSerialNodes) {
      plan_range(0, n);
    } else {
      run_build_arena(threads, [&] { plan_descendants(0, 1, n); });
      plan_node(0);
    }
  }

  // Triangles under a BVH2 node, and the first of them in leaf order (a
  // subtree's triangles are contiguous: the nodes are depth-first).
  std::uint32_t triangles(std::uint32_t node) const { return nodes_[node].triangles; }
  std::uint32_t first(std::uint32_t node) const { return nodes_[node].first; }
  // Whether a node the plan keeps becomes one leaf of its subtree's triangles.
  bool is_leaf(std::uint32_t node) const { return nodes_[node].leaf; }
  // Whether the root becomes one leaf (under a node of its own, which it
  // pays for either way, so it is weighed against its children alone).
  bool root_is_leaf() const {
    const PlannedNode& root = nodes_[0];
    if (always_leaf(0)) return true;
    int unused = 0;
    return root.leaf && leaf_cost(0) <= pair_cost(0, root.slots, unused);
  }

  // The BVH2 nodes that fill the wide node made of inner node `node`'s
  // subtree, in the BVH2's left-to-right order (so its depth-first leaf
  // order); returns how many, 2 to Width.
  int children(std::uint32_t node, std::uint32_t (&out)[Width]) const {
    int count = 0;
    split(node, nodes_[node].slots, out, count);
    return count;
  }

 private:
  struct PlannedNode {
    // forest[k - 1]: the least SAH cost of covering the subtree with at
    // most k wide-tree children (nodes or leaves); forest[0] is the cost of
    // the subtree as one child. Flat from slots on.
    std::array<float, Width> forest;
    std::uint32_t triangles, first;
    std::uint8_t slots;  // the most children the subtree can fill, at most Width
    bool leaf;
  };

  // A BVH2 leaf, or a subtree that fits one pack, is one leaf, always: the
  // binary tree's extra boxes would cost more SIMD box tests than the lanes
  // they save. (Needs the node's triangle count planned.)
  bool always_leaf(std::uint32_t node) const {
    return binary_.nodes[node].is_leaf() || nodes_[node].triangles <= kPackWidth;
  }

  float leaf_cost(std::uint32_t node) const {
    const std::uint32_t packs = (nodes_[node].triangles + kPackWidth - 1) / kPackWidth;
    return binary_.nodes[node].bounds().half_area() * triangle_cost_ * float(packs * kPackWidth);
  }

  // The least cost of the two children of inner node `node` in `slots`
  // slots (2 <= slots <= its own slots), and how many of them the left
  // child takes (the first of equal costs). Only the splits that give each
  // child no more slots than it can fill are tried: the rest cost the same
  // as one of them, and skipping them keeps the small nodes at the bottom
  // of the tree, most of it, cheap.
  float pair_cost(std::uint32_t node, int slots, int& left_slots) const {
    const PlannedNode& left = nodes_[binary_.nodes[node].first_index];
    const PlannedNode& right = nodes_[binary_.nodes[node].first_index + 1];
    const int first = std::max(1, slots - int(right.slots)), last = std::min(slots - 1, int(left.slots));
    float best = left.forest[first - 1] + right.forest[slots - first - 1];
    left_slots = first;
    for (int k = first + 1; k <= last; ++k) {
      const float cost = left.forest[k - 1] + right.forest[slots - k - 1];
      if (cost < best) {
        best = cost;
        left_slots = k;
      }
    }
    return best;
  }

  // Appends the children that cover the subtree of inner node `node`,
  // opened, in `slots` slots.
  void split(std::uint32_t node, int slots, std::uint32_t (&out)[Width], int& count) const {
    int left_slots = 1;
    pair_cost(node, slots, left_slots);
    const std::uint32_t left = binary_.nodes[node].first_index;
    place(left, left_slots, out, count);
    place(left + 1, slots - left_slots, out, count);
  }

  // Appends the children that cover `node`'s subtree in at most `slots`.
  void place(std::uint32_t node, int slots, std::uint32_t (&out)[Width], int& count) const {
    const PlannedNode& planned = nodes_[node];
    slots = std::min(slots, int(planned.slots));
    if (slots == 1 || planned.forest[0] <= planned.forest[slots - 1]) {
      out[count++] = node;
      return;
    }
    split(node, slots, out, count);
  }

  // Below this many nodes a subtree is planned in one loop.
  static constexpr std::size_t kSerialNodes = 4096;

  // Plans nodes [begin, end) of a range that holds every descendant of
  // each node in it: children come after their parent, so a reverse loop
  // plans them first.
  void plan_range(std::size_t begin, std::size_t end) {
    for (std::size_t i = end; i-- > begin;) plan_node(static_cast<std::uint32_t>(i));
  }

  // Plans the descendants of inner node `node`, which are [begin, end) in the
  // depth-first layout: its child pair, then the left child's descendants,
  // then the right child's. The two children's are planned concurrently.
  void plan_descendants(std::uint32_t node, std::size_t begin, std::size_t end) {
    if (end - begin <= kSerialNodes) {
      plan_range(begin, end);
      return;
    }
    const std::uint32_t left = binary_.nodes[node].first_index, right = left + 1;
    const bool left_inner = !binary_.nodes[left].is_leaf(), right_inner = !binary_.nodes[right].is_leaf();
    const std::size_t middle = right_inner ? binary_.nodes[right].first_index : end;
    fork_join([&] { if (left_inner) plan_descendants(left, begin + 2, middle); },
              [&] { if (right_inner) plan_descendants(right, middle, end); });
    plan_node(right);
    plan_node(left);
  }

  void plan_node(std::uint32_t i) {
    const Bvh2Node& node = binary_.nodes[i];
    PlannedNode& planned = nodes_[i];
    if (node.is_leaf()) {
      planned.triangles = node.triangle_count;
      planned.first = node.first_index;
    } else {
      const PlannedNode& left = nodes_[node.first_index];
      const PlannedNode& right = nodes_[node.first_index + 1];
      planned.triangles = left.triangles + right.triangles;
      planned.first = left.first;
      planned.slots = std::uint8_t(std::min(Width, int(left.slots) + int(right.slots)));
    }
    if (always_leaf(i)) {
      planned.leaf = true;
      planned.slots = 1;
      planned.forest.fill(leaf_cost(i));
      return;
    }
    const int slots = planned.slots;
    float pairs[Width];
    for (int k = 2; k <= slots; ++k) {
      int unused = 0;
      pairs[k - 1] = pair_cost(i, k, unused);
    }
    const float node_cost = node.bounds().half_area() * traversal_cost_ + pairs[slots - 1];
    // Up to two packs may stay one leaf where that costs less than a node.
    planned.leaf = planned.triangles <= 2 * kPackWidth && leaf_cost(i) <= node_cost;
    const float whole = planned.leaf ? leaf_cost(i) : node_cost;
    planned.forest[0] = whole;
    for (int k = 2; k <= slots; ++k) planned.forest[k - 1] = std::min(whole, pairs[k - 1]);
    for (int k = slots + 1; k <= Width; ++k) planned.forest[k - 1] = planned.forest[slots - 1];
  }

  const Bvh2& binary_;
  float traversal_cost_, triangle_cost_;
  std::unique_ptr<PlannedNode[]> nodes_;
};

}  // namespace rtaccel::bvh
