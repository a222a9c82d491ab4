// PLOC builder; see the header for the algorithm.
#include "rtaccel/bvh/ploc_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "huge_pages.hpp"
#include "morton_order.hpp"
#include "rtaccel/bvh/morton_builder.hpp"
#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
// Clusters searched per task.
constexpr std::size_t kSearchChunk = 4096;

// Four floats in one register (GCC/Clang vector extensions): the distances
// to four neighbours at once.
using Lanes = float __attribute__((vector_size(16)));
using IntLanes = std::int32_t __attribute__((vector_size(16)));
constexpr int kLanes = 4;

inline Lanes load(const float* from) {
  Lanes lanes;
  std::memcpy(&lanes, from, sizeof lanes);
  return lanes;
}
inline Lanes lanes_min(Lanes a, Lanes b) { return b < a ? b : a; }
inline Lanes lanes_max(Lanes a, Lanes b) { return a < b ? b : a; }

// The clusters in Morton order: their boxes axis by axis (for the vector
// distances; kLanes - 1 entries of padding past the end, never counted),
// and each one's node: a leaf whose first_index is its primitive, or an
// inner node whose first_index is its child pair in the pool.
struct Clusters {
  std::vector<float> box[6];  // min x, y, z, max x, y, z
  std::vector<Bvh2Node> node;
  std::size_t count = 0;

  explicit Clusters(std::size_t capacity) {
    for (std::vector<float>& axis : box) resize_on_huge_pages(axis, capacity + kLanes - 1);
    resize_on_huge_pages(node, capacity);
  }
  Aabb bounds(std::size_t i) const { return {{box[0][i], box[1][i], box[2][i]}, {box[3][i], box[4][i], box[5][i]}}; }
  void set(std::size_t i, const Bvh2Node& content) {
    node[i] = content;
    for (int axis = 0; axis < 3; ++axis) {
      box[axis][i] = content.bounds_min[axis];
      box[axis + 3][i] = content.bounds_max[axis];
    }
  }
};

// The nearest cluster to i within `radius` places on either side: the
// smallest half area of the union, ties to the lower index, which makes the
// relation consistent (the pair of least (distance, lower index, higher
// index) is always mutual, so every round merges at least one pair).
std::uint32_t nearest_neighbour(const Clusters& clusters, std::size_t i, std::size_t radius) {
  const std::size_t first = i > radius ? i - radius : 0;
  const std::size_t last = std::min(clusters.count - 1, i + radius);  // inclusive
  Lanes own[6];
  for (int k = 0; k < 6; ++k) own[k] = Lanes{} + clusters.box[k][i];
  Lanes best = Lanes{} + kInfinity;
  IntLanes best_index = IntLanes{} - 1;
  const IntLanes lane_offsets = {0, 1, 2, 3};
  for (std::size_t j = first; j <= last; j += kLanes) {
    const Lanes ex = lanes_max(own[3], load(&clusters.box[3][j])) - lanes_min(own[0], load(&clusters.box[0][j]));
    const Lanes ey = lanes_max(own[4], load(&clusters.box[4][j])) - lanes_min(own[1], load(&clusters.box[1][j]));
    const Lanes ez = lanes_max(own[5], load(&clusters.box[5][j])) - lanes_min(own[2], load(&clusters.box[2][j]));
    Lanes distance = ex * ey + ey * ez + ez * ex;
    const IntLanes index = lane_offsets + static_cast<std::int32_t>(j);
    const IntLanes counted = (index <= static_cast<std::int32_t>(last)) & (index != static_cast<std::int32_t>(i));
    distance = counted ? distance : Lanes{} + kInfinity;
    // Strictly less: within a lane the lower index keeps a tie.
    const IntLanes nearer = distance < best;
    best = nearer ? distance : best;
    best_index = nearer ? index : best_index;
  }
  std::uint32_t chosen = kNone;
  float chosen_distance = kInfinity;
  for (int lane = 0; lane < kLanes; ++lane) {
    if (best_index[lane] < 0) continue;
    const auto index = static_cast<std::uint32_t>(best_index[lane]);
    if (best[lane] < chosen_distance || (best[lane] == chosen_distance && index < chosen)) {
      chosen_distance = best[lane];
      chosen = index;
    }
  }
  return chosen;
}

// One round: every cluster's nearest neighbour (across threads where
// `parallel`), then mutual pairs merged in place of the lower one and the
// rest kept, in order. Merged pairs' nodes go to the pool.
void cluster_round(Clusters& clusters, std::vector<std::uint32_t>& nearest, std::vector<Bvh2Node>& pool,
                   std::size_t radius, bool parallel) {
  const auto search = [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) nearest[i] = nearest_neighbour(clusters, i, radius);
  };
  if (parallel && clusters.count > kSearchChunk) {
    for_each_chunk(clusters.count, kSearchChunk, search);
  } else {
    search(0, 0, clusters.count);
  }
  // In place: cluster i is written at kept <= i, after every read of an
  // index below i, and its partner j > i is read before kept passes it.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < clusters.count; ++i) {
    const std::uint32_t j = nearest[i];
    if (nearest[j] != i) {
      clusters.set(kept++, clusters.node[i]);
      continue;
    }
    if (j < i) continue;  // merged with j already
    Bvh2Node joined;
    joined.first_index = static_cast<std::uint32_t>(pool.size());
    joined.triangle_count = 0;
    Aabb box = clusters.bounds(i);
    box.extend(clusters.bounds(j));
    joined.bounds_min = box.min;
    joined.bounds_max = box.max;
    pool.push_back(clusters.node[i]);
    pool.push_back(clusters.node[j]);
    clusters.set(kept++, joined);
  }
  clusters.count = kept;
}

}  // namespace

Bvh2 PlocBuilder::build(const TriangleMesh& mesh) const {
  const bool parallel = options_.threads != 1;
  MortonOrder order = sort_along_morton_curve(mesh, options_.threads);
  const std::vector<BuildPrimitive>& primitives = order.primitives;
  Bvh2 bvh;
  if (primitives.empty()) return bvh;
  Aabb scene;
  for (const BuildPrimitive& primitive : primitives) scene.extend(primitive.bounds);
  // Float areas of every union stay finite within a box of finite area.
  if (!std::isfinite(scene.half_area())) return MortonBuilder(options_, 8).build(mesh);

  const std::size_t n = primitives.size();
  std::vector<Bvh2Node> pool;  // child pairs, in the order they were merged
  reserve_on_huge_pages(pool, 2 * n);
  Bvh2Node root;
  {
    Clusters clusters(n);
    clusters.count = n;
    for (std::size_t i = 0; i < n; ++i) {
      Bvh2Node leaf;
      leaf.bounds_min = primitives[i].bounds.min;
      leaf.bounds_max = primitives[i].bounds.max;
      leaf.first_index = static_cast<std::uint32_t>(i);
      leaf.triangle_count = 1;
      clusters.set(i, leaf);
    }
    std::vector<std::uint32_t> nearest;
    resize_on_huge_pages(nearest, n);
    run_build_arena(options_.threads, [&] {
      while (clusters.count > 1) cluster_round(clusters, nearest, pool, search_radius_, parallel);
    });
    root = clusters.node[0];
  }

  // Leaves by the SAH, bottom up (the pool holds children before their
  // parents): a subtree of at most sah_max_leaf_size triangles becomes one
  // leaf where that costs less than its nodes, a leaf costing its triangles
  // in whole blocks of leaf_block_, as BinnedSahBuilder costs them.
  std::vector<std::uint32_t> subtree_triangles(pool.size());
  std::vector<double> subtree_cost(pool.size());
  std::vector<bool> becomes_leaf(pool.size());
  const auto tested = [&](std::size_t count) { return double((count + leaf_block_ - 1) / leaf_block_ * leaf_block_); };
  const auto evaluate = [&](const Bvh2Node& node, std::uint32_t& triangles, double& cost) {
    const double area = node.bounds().half_area();
    if (node.is_leaf()) {
      triangles = node.triangle_count;
      cost = options_.sah_triangle_cost * area * tested(triangles);
      return true;
    }
    const std::uint32_t left = node.first_index, right = left + 1;
    triangles = subtree_triangles[left] + subtree_triangles[right];
    const double split = options_.sah_traversal_cost * area + subtree_cost[left] + subtree_cost[right];
    const double leaf = triangles <= options_.sah_max_leaf_size
                            ? options_.sah_triangle_cost * area * tested(triangles)
                            : std::numeric_limits<double>::infinity();
    cost = std::min(leaf, split);
    return leaf <= split;
  };
  for (std::size_t k = 0; k < pool.size(); ++k)
    becomes_leaf[k] = evaluate(pool[k], subtree_triangles[k], subtree_cost[k]);
  std::uint32_t root_triangles = 0;
  double root_cost = 0;
  const bool root_is_leaf = evaluate(root, root_triangles, root_cost);

  // Depth first, siblings adjacent, each leaf's triangles next in leaf
  // order; boxes stored padded, as the other builders store them.
  reserve_on_huge_pages(bvh.nodes, 2 * n - 1);
  std::vector<BuildPrimitive> leaf_order;
  reserve_on_huge_pages(leaf_order, n);
  // Appends the triangles under a pool node to the leaf order.
  std::vector<std::uint32_t> gather;
  const auto append_triangles = [&](const Bvh2Node& top) {
    if (top.is_leaf()) {
      leaf_order.push_back(primitives[top.first_index]);
      return;
    }
    gather.assign({top.first_index + 1, top.first_index});
    while (!gather.empty()) {
      const Bvh2Node& node = pool[gather.back()];
      gather.pop_back();
      if (node.is_leaf()) {
        leaf_order.push_back(primitives[node.first_index]);
      } else {
        gather.push_back(node.first_index + 1);
        gather.push_back(node.first_index);
      }
    }
  };
  bvh.nodes.push_back(root);
  struct Pending {
    std::uint32_t index;  // in bvh.nodes
    std::uint32_t from;   // in the pool; kNone for the root
    unsigned depth;
  };
  std::vector<Pending> stack{{0, kNone, 0}};
  unsigned depth_reached = 0;
  while (!stack.empty()) {
    const Pending task = stack.back();
    stack.pop_back();
    depth_reached = std::max(depth_reached, task.depth);
    Bvh2Node& node = bvh.nodes[task.index];
    const Aabb padded = padded_node_bounds(node.bounds());
    node.bounds_min = padded.min;
    node.bounds_max = padded.max;
    if (task.from == kNone ? root_is_leaf : becomes_leaf[task.from]) {
      const Bvh2Node content = node;
      node.first_index = static_cast<std::uint32_t>(leaf_order.size());
      node.triangle_count = task.from == kNone ? root_triangles : subtree_triangles[task.from];
      append_triangles(content);
      continue;
    }
    const std::uint32_t pair = node.first_index;
    const auto placed = static_cast<std::uint32_t>(bvh.nodes.size());
    node.first_index = placed;  // the last use of `node`: the push_backs may move it
    bvh.nodes.push_back(pool[pair]);
    bvh.nodes.push_back(pool[pair + 1]);
    stack.push_back({placed + 1, pair + 1, task.depth + 1});
    stack.push_back({placed, pair, task.depth + 1});
  }
  if (depth_reached > options_.max_depth) return MortonBuilder(options_, 8).build(mesh);
  std::vector<Bvh2Node>().swap(pool);
  run_build_arena(options_.threads, [&] { store_leaf_order(mesh, leaf_order, parallel, bvh); });
  return bvh;
}

}  // namespace rtaccel::bvh
