// Reinsertion optimisation; see the header for the algorithm.
#include "rtaccel/bvh/reinsertion_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();
// Candidates searched per task.
constexpr std::size_t kSearchChunk = 256;

// Half the surface area in double: the sums along a path stay finite and
// exact enough for boxes of any finite size.
double area_of(const Aabb& box) {
  if (box.is_empty()) return 0.0;
  const double x = double(box.max.x) - double(box.min.x);
  const double y = double(box.max.y) - double(box.min.y);
  const double z = double(box.max.z) - double(box.min.z);
  return x * y + y * z + z * x;
}

Aabb union_of(const Aabb& a, const Aabb& b) {
  Aabb box = a;
  box.extend(b);
  return box;
}

struct Move {
  std::uint32_t from = kNoNode, to = kNoNode;
  double gain = 0;  // inner area removed
};

class Reinserter {
 public:
  Reinserter(Bvh2& bvh, const ReinsertionOptions& options)
      : nodes_(bvh.nodes), options_(options), parent_(nodes_.size(), kNoNode), height_(nodes_.size(), 0) {
    // Parents, and the nodes in depth-first preorder: reversed, children
    // come before their parents.
    std::vector<std::uint32_t> order;
    order.reserve(nodes_.size());
    std::vector<std::uint32_t> stack{0};
    while (!stack.empty()) {
      const std::uint32_t index = stack.back();
      stack.pop_back();
      order.push_back(index);
      const Bvh2Node& node = nodes_[index];
      if (node.is_leaf()) continue;
      for (std::uint32_t child = node.first_index; child < node.first_index + 2; ++child) {
        parent_[child] = index;
        stack.push_back(child);
      }
    }
    // Inner boxes as the unions of their children's, heights bottom up, so
    // that the first round's gains are the tree's and not a builder's padding.
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      Bvh2Node& node = nodes_[*it];
      if (node.is_leaf()) continue;
      set_bounds(node, union_of(nodes_[node.first_index].bounds(), nodes_[node.first_index + 1].bounds()));
      height_[*it] = 1 + std::max(height_[node.first_index], height_[node.first_index + 1]);
    }
    min_gain_ = 1e-7 * area_of(nodes_[0].bounds());
  }

  double inner_area() const {
    double sum = 0;
    for (const Bvh2Node& node : nodes_)
      if (!node.is_leaf()) sum += area_of(node.bounds());
    return sum;
  }

  // One round: the best move of each candidate, then the non-conflicting ones applied. Returns the moves made.
  std::size_t round() {
    std::vector<std::uint32_t> candidates = largest_nodes();
    std::vector<Move> moves(candidates.size());
    const auto search = [&](std::size_t, std::size_t begin, std::size_t end) {
      std::vector<std::pair<double, std::uint32_t>> stack;
      for (std::size_t i = begin; i < end; ++i) moves[i] = best_move(candidates[i], stack);
    };
    if (options_.threads == 1) {
      search(0, 0, candidates.size());
    } else {
      run_build_arena(options_.threads, [&] { for_each_chunk(candidates.size(), kSearchChunk, search); });
    }
    std::erase_if(moves, [&](const Move& move) { return !(move.gain > min_gain_); });
    std::sort(moves.begin(), moves.end(), [](const Move& a, const Move& b) {
      return a.gain > b.gain || (a.gain == b.gain && a.from < b.from);
    });
    std::vector<bool> touched(nodes_.size(), false);
    std::size_t applied = 0;
    for (const Move& move : moves) applied += apply(move, touched);
    return applied;
  }

 private:
  static void set_bounds(Bvh2Node& node, const Aabb& box) {
    node.bounds_min = box.min;
    node.bounds_max = box.max;
  }
  std::uint32_t sibling_of(std::uint32_t index) const {
    const std::uint32_t first = nodes_[parent_[index]].first_index;
    return index == first ? first + 1 : first;
  }

  // Every node but the root, the largest first (ties by index, so the
  // choice does not depend on the sort).
  std::vector<std::uint32_t> largest_nodes() const {
    std::vector<std::pair<double, std::uint32_t>> by_area;
    by_area.reserve(nodes_.size() - 1);
    for (std::uint32_t i = 1; i < nodes_.size(); ++i) by_area.emplace_back(area_of(nodes_[i].bounds()), i);
    const auto count = std::max<std::size_t>(
        1, std::min(by_area.size(), static_cast<std::size_t>(double(options_.batch_fraction) * double(by_area.size()))));
    const auto larger = [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); };
    std::nth_element(by_area.begin(), by_area.begin() + std::ptrdiff_t(count - 1), by_area.end(), larger);
    std::vector<std::uint32_t> chosen(count);
    for (std::size_t i = 0; i < count; ++i) chosen[i] = by_area[i].second;
    std::sort(chosen.begin(), chosen.end());
    return chosen;
  }

  // Where moving `node` removes the most inner area. Cutting it out removes
  // its parent and shrinks every ancestor that no longer holds it; putting
  // it next to a node x adds the union of the two and grows x's ancestors
  // up to where the path to the node joins. The search walks up the path,
  // searching each sibling subtree by branch and bound: below x no move can
  // gain more than what is left after x's ancestors grow, minus the node's
  // own area (any union holds it).
  Move best_move(std::uint32_t node, std::vector<std::pair<double, std::uint32_t>>& stack) const {
    Move best{node, kNoNode, 0.0};
    const Aabb box = nodes_[node].bounds();
    const double own_area = area_of(box);
    const std::uint32_t parent = parent_[node];
    const std::uint32_t sibling = sibling_of(node);
    double removed = area_of(nodes_[parent].bounds());
    const auto search = [&](std::uint32_t subtree_root) {
      stack.clear();
      stack.emplace_back(removed, subtree_root);
      while (!stack.empty()) {
        const auto [gain_above, x] = stack.back();
        stack.pop_back();
        if (gain_above - own_area <= best.gain) continue;
        const Aabb& x_box = nodes_[x].bounds();
        const double gain = gain_above - area_of(union_of(x_box, box));
        // Next to the sibling it would only rebuild the parent.
        if (gain > best.gain && x != sibling) best = {node, x, gain};
        if (nodes_[x].is_leaf()) continue;
        const double below = gain + area_of(x_box);
        stack.emplace_back(below, nodes_[x].first_index);
        stack.emplace_back(below, nodes_[x].first_index + 1);
      }
    };
    search(sibling);
    Aabb without = nodes_[sibling].bounds();  // the pivot's box once the node is cut out
    for (std::uint32_t pivot = parent; pivot != 0;) {
      const std::uint32_t other = sibling_of(pivot), up = parent_[pivot];
      search(other);
      without.extend(nodes_[other].bounds());
      removed += area_of(nodes_[up].bounds()) - area_of(without);
      pivot = up;
    }
    return best;
  }

  // Applies a move unless an earlier move of this round changed one of the
  // nodes it names, or it would put a leaf past max_depth; returns whether
  // it did. A move keeps the node count: the pair that held the node and
  // its sibling now holds the target and the node, under a new inner node
  // where the target was, and the sibling takes the parent's place.
  bool apply(const Move& move, std::vector<bool>& touched) {
    const std::uint32_t node = move.from, target = move.to;
    const std::uint32_t parent = parent_[node], sibling = sibling_of(node);
    const std::uint32_t target_parent = parent_[target];
    for (std::uint32_t index : {node, sibling, parent, target, target_parent})
      if (index != kNoNode && touched[index]) return false;
    if (target == parent || target == sibling) return false;
    // The target's depth, and that it is not inside the moved subtree.
    unsigned target_depth = 0;
    for (std::uint32_t x = target; x != 0; x = parent_[x]) {
      if (x == node) return false;
      ++target_depth;
    }
    if (target_depth + 1 + std::max(height_[node], height_[target]) > options_.max_depth) return false;
    for (std::uint32_t index : {node, sibling, parent, target, target_parent})
      if (index != kNoNode) touched[index] = true;

    const std::uint32_t pair = nodes_[parent].first_index;
    const Bvh2Node moved = nodes_[node];
    const unsigned moved_height = height_[node];
    place(parent, nodes_[sibling], height_[sibling]);
    place(pair, nodes_[target], height_[target]);
    place(pair + 1, moved, moved_height);
    parent_[pair] = parent_[pair + 1] = target;
    Bvh2Node joined;
    joined.first_index = pair;
    joined.triangle_count = 0;
    nodes_[target] = joined;
    refit_up(target);
    refit_up(parent);
    return true;
  }

  // Stores `content` at `index`, its children pointing back to it.
  void place(std::uint32_t index, const Bvh2Node& content, unsigned height) {
    nodes_[index] = content;
    height_[index] = height;
    if (!content.is_leaf()) parent_[content.first_index] = parent_[content.first_index + 1] = index;
  }

  // Inner boxes and heights from `index` up to the root.
  void refit_up(std::uint32_t index) {
    for (std::uint32_t x = index; x != kNoNode; x = parent_[x]) {
      Bvh2Node& inner = nodes_[x];
      if (inner.is_leaf()) continue;
      set_bounds(inner, union_of(nodes_[inner.first_index].bounds(), nodes_[inner.first_index + 1].bounds()));
      height_[x] = 1 + std::max(height_[inner.first_index], height_[inner.first_index + 1]);
    }
  }

  std::vector<Bvh2Node>& nodes_;
  ReinsertionOptions options_;
  std::vector<std::uint32_t> parent_;
  std::vector<unsigned> height_;  // edges down to the deepest leaf
  double min_gain_ = 0;
};

// Renumbers the nodes depth-first, siblings adjacent, and puts the
// triangles in the new leaf order.
void lay_out_depth_first(Bvh2& bvh) {
  std::vector<Bvh2Node> nodes;
  nodes.reserve(bvh.nodes.size());
  std::vector<TriangleVertices> triangles;
  triangles.reserve(bvh.triangles.size());
  std::vector<std::uint32_t> ids;
  ids.reserve(bvh.triangle_ids.size());
  nodes.push_back(bvh.nodes[0]);
  // (old index, new index), right child pushed first so the left is laid out first.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> stack{{0, 0}};
  while (!stack.empty()) {
    const auto [old_index, new_index] = stack.back();
    stack.pop_back();
    const Bvh2Node old = bvh.nodes[old_index];
    if (old.is_leaf()) {
      nodes[new_index].first_index = static_cast<std::uint32_t>(triangles.size());
      for (std::uint32_t i = old.first_index; i < old.first_index + old.triangle_count; ++i) {
        triangles.push_back(bvh.triangles[i]);
        ids.push_back(bvh.triangle_ids[i]);
      }
      continue;
    }
    const auto pair = static_cast<std::uint32_t>(nodes.size());
    nodes[new_index].first_index = pair;
    nodes.push_back(bvh.nodes[old.first_index]);
    nodes.push_back(bvh.nodes[old.first_index + 1]);
    stack.emplace_back(old.first_index + 1, pair + 1);
    stack.emplace_back(old.first_index, pair);
  }
  bvh.nodes = std::move(nodes);
  bvh.triangles = std::move(triangles);
  bvh.triangle_ids = std::move(ids);
}

}  // namespace

ReinsertionResult optimize_by_reinsertion(Bvh2& bvh, const ReinsertionOptions& options) {
  ReinsertionResult result;
  if (bvh.nodes.size() < 3 || !std::isfinite(area_of(bvh.nodes[0].bounds()))) return result;
  Reinserter reinserter(bvh, options);
  result.inner_area_before = reinserter.inner_area();
  for (unsigned round = 0; round < options.rounds; ++round) {
    const std::size_t moves = reinserter.round();
    result.moves += moves;
    if (moves == 0) break;
  }
  result.inner_area_after = reinserter.inner_area();
  lay_out_depth_first(bvh);
  return result;
}

}  // namespace rtaccel::bvh
