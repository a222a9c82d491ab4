// BVH2 -> wide BVH collapse: the plan's tree written as blocks, the
// subtrees of a large tree concurrently.
#include <algorithm>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

#include "collapse_plan.hpp"
#include "huge_pages.hpp"
#include "wide_leaf_packs.hpp"
#include "top_down_builder.hpp"
#include "wide_shape.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"

namespace rtaccel::bvh {

namespace {

// Where the collapse writes next, and what it has written since the
// cursor was made: a subtree written concurrently with others has a cursor
// of its own, placed where the serial walk would have reached it.
struct CollapseCursor {
  std::size_t block = 0;         // the next free block
  bool half_block_free = false;  // index packs: block - 1's second half holds no pack yet
  std::size_t node = 0;          // the next entry of node_blocks
  std::size_t leaves = 0, leaf_triangles = 0, max_leaf_triangles = 0;
  std::size_t packs = 0, triangle_references = 0;
  unsigned max_depth = 0;

  void add_counts(const CollapseCursor& other) {
    leaves += other.leaves;
    leaf_triangles += other.leaf_triangles;
    max_leaf_triangles = std::max(max_leaf_triangles, other.max_leaf_triangles);
    packs += other.packs;
    triangle_references += other.triangle_references;
    max_depth = std::max(max_depth, other.max_depth);
  }
};

template <int Width>
class WideCollapser {
 public:
  WideCollapser(const Bvh2& binary, WideBvh<Width>& wide, float traversal_cost, float triangle_cost,
                WideShape& shape, unsigned threads, const TriangleMesh* mesh)
      : binary_(binary),
        corners_{binary, binary.triangles.size() == binary.triangle_ids.size() ? nullptr : mesh},
        wide_(wide),
        traversal_cost_(traversal_cost),
        triangle_cost_(triangle_cost),
        shape_(shape),
        threads_(threads),
        plan_(binary, traversal_cost, triangle_cost, threads) {}

  void run() {
    if (binary_.nodes.empty()) return;
    if (binary_.triangles.size() != binary_.triangle_ids.size() && corners_.mesh == nullptr)
      throw std::invalid_argument("collapse_to_wide: the BVH2 holds its triangles' ids only, and no mesh was given");
    // Measured: about one pack (5 blocks) per 3.75 triangles and one node
    // (7 blocks) per five packs, 1.7 blocks per triangle (Morton trees 1.9),
    // so 2.5 leaves room without a reallocation (a copy of the whole tree).
    // With index packs (a tenth of a vertex pack's bytes) the nodes are
    // most of the tree: about 0.7 blocks per triangle.
    const std::size_t triangles = binary_.triangle_ids.size();
    // On huge pages: fewer faults while it is written, fewer TLB misses
    // while it is traced.
    reserve_on_huge_pages(wide_.blocks,
                          (wide_.leaves == WideLeaves::index_packs ? triangles * 3 / 4 : triangles * 5 / 2) +
                              WideBvh<Width>::kNodeBlocks);
    CollapseCursor top;
    ChildCosts root_costs;
    if (plan_.root_is_leaf()) {
      // The root becomes the wide root's only child when it is a leaf, so
      // the kernel always starts at a node.
      const std::uint32_t root = new_node<true>(top);
      const Aabb bounds = binary_.nodes[0].bounds();
      root_costs.count = 1;
      set_child<true>(root, 0, bounds,
                      make_leaf<true>(top, plan_.first(0), plan_.triangles(0), 1, bounds, root_costs.cost[0]));
    } else {
      Frontier frontier{concurrent_subtrees(), 0};
      collapse<true>(0, 0, root_costs, top, &frontier, nullptr);
      write_subtrees(frontier.subtrees, top);
    }
    wide_.pack_count = top.packs;
    wide_.triangle_references = top.triangle_references;
    wide_.max_depth = top.max_depth;
    shape_.leaves = top.leaves;
    shape_.leaf_triangles = top.leaf_triangles;
    shape_.max_leaf_triangles = top.max_leaf_triangles;
    // wide_sah_cost's sum, term by term in its order, so the same double.
    const Aabb root_bounds = wide_.bounds();
    const double root_area = root_bounds.half_area();
    shape_.sah_cost = root_area > 0 ? node_cost(root_bounds, root_costs) / root_area : 0.0;
  }

 private:
  // The SAH costs of a node's children, by slot (sah_cost_of's terms).
  struct ChildCosts {
    double cost[Width] = {};
    int count = 0;
  };
  // A node's SAH cost as sah_cost_of sums it: its traversal, then its
  // children in slot order.
  double node_cost(const Aabb& bounds, const ChildCosts& children) const {
    const double area = bounds.half_area();
    double cost = area * traversal_cost_;
    for (int slot = 0; slot < children.count; ++slot) cost += children.cost[slot];
    return cost;
  }

  struct ChildrenLog {
    std::vector<std::uint32_t> entries;  // per node: the count, then the children
    std::size_t next = 0;
  };

  // A subtree written on its own: first measured (its blocks, nodes,
  // statistics and costs, from a cursor at zero), then placed in the
  // serial walk's order, then written at its place.
  struct Subtree {
    std::uint32_t binary_index;
    unsigned depth;
    CollapseCursor measured;
    ChildCosts costs;
    std::size_t first_block = 0, first_node = 0;
    // The plan's children of each of its wide nodes, in the walk's order:
    // recorded while measuring, replayed while writing.
    ChildrenLog children;
  };
  struct Frontier {
    std::vector<Subtree> subtrees;  // in the depth-first order of the serial walk
    std::size_t next;
  };

  // Subtrees of a large tree to measure and write concurrently: the inner
  // children of the top wide nodes whose triangles are at most a share of
  // the whole, found in the order the walk reaches them. None on one thread.
  std::vector<Subtree> concurrent_subtrees() const {
    std::vector<Subtree> subtrees;
    const unsigned threads = threads_ == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads_;
    const std::size_t triangles = binary_.triangle_ids.size();
    if (threads == 1 || triangles < 2 * kMinSubtreeTriangles) return subtrees;
    const std::size_t share = std::max(kMinSubtreeTriangles, triangles / (kSubtreesPerThread * threads));
    gather_subtrees(0, 0, share, subtrees);
    run_build_arena(threads_, [&] {
      for_each_chunk(subtrees.size(), 1, [&](std::size_t, std::size_t begin, std::size_t) {
        Subtree& subtree = subtrees[begin];
        collapse<false>(subtree.binary_index, subtree.depth, subtree.costs, subtree.measured, nullptr,
                        &subtree.children);
      });
    });
    return subtrees;
  }
  // Measured on two threads (armadillo, refined_elephant, uniform 1M): 2, 8
  // and 32 subtrees per thread wrote within 5% of each other on the meshes,
  // 8 the fastest on refined_elephant, 32 17% slower on uniform 1M; 1 left
  // the soup's write unshared.
  static constexpr std::size_t kMinSubtreeTriangles = 2048;
  static constexpr std::size_t kSubtreesPerThread = 8;

  void gather_subtrees(std::uint32_t binary_index, unsigned depth, std::size_t share,
                       std::vector<Subtree>& subtrees) const {
    std::uint32_t children[Width];
    const int count = plan_.children(binary_index, children);
    for (int slot = 0; slot < count; ++slot) {
      if (plan_.is_leaf(children[slot])) continue;
      if (plan_.triangles(children[slot]) <= share) {
        subtrees.push_back({children[slot], depth + 1, {}, {}, 0, 0, {}});
      } else {
        gather_subtrees(children[slot], depth + 1, share, subtrees);
      }
    }
  }

  void write_subtrees(std::vector<Subtree>& subtrees, const CollapseCursor& top) {
    if (top.block > ChildRef::kLeafBit)
      throw std::length_error("wide BVH: more than 2^31 blocks of nodes and packs");
    ensure_blocks(top.block);
    if (wide_.node_blocks.size() < top.node) wide_.node_blocks.resize(top.node);
    if (subtrees.empty()) return;
    run_build_arena(threads_, [&] {
      for_each_chunk(subtrees.size(), 1, [&](std::size_t, std::size_t begin, std::size_t) {
        Subtree& subtree = subtrees[begin];
        CollapseCursor at;
        at.block = subtree.first_block;
        at.node = subtree.first_node;
        ChildCosts unused;
        collapse<true>(subtree.binary_index, subtree.depth, unused, at, nullptr, &subtree.children);
      });
    });
  }

  // Creates the wide node for the inner BVH2 node `binary_index`, then its
  // subtrees, in depth-first order, at `at`; returns its first block, with
  // its children's SAH costs in `costs`. kWrite false: only moves the
  // cursor and counts, as writing would. A frontier's subtrees are skipped
  // over by their measured size, to be written later.
  template <bool kWrite>
  std::uint32_t collapse(std::uint32_t binary_index, unsigned depth, ChildCosts& costs, CollapseCursor& at,
                         Frontier* frontier, ChildrenLog* log) const {
    at.max_depth = std::max(at.max_depth, depth);
    std::uint32_t children[Width];
    const int count = children_of<kWrite>(binary_index, children, log);
    const std::uint32_t index = new_node<kWrite>(at);
    // Leaves first, so that their packs follow this node in memory; then
    // the inner children's subtrees.
    costs.count = count;
    for (int slot = 0; slot < count; ++slot) {
      if (!plan_.is_leaf(children[slot])) continue;
      const Aabb bounds = binary_.nodes[children[slot]].bounds();
      set_child<kWrite>(index, slot, bounds,
                        make_leaf<kWrite>(at, plan_.first(children[slot]), plan_.triangles(children[slot]),
                                          depth + 1, bounds, costs.cost[slot]));
    }
    for (int slot = 0; slot < count; ++slot) {
      if (plan_.is_leaf(children[slot])) continue;
      const Aabb bounds = binary_.nodes[children[slot]].bounds();
      if (frontier != nullptr && frontier->next < frontier->subtrees.size() &&
          frontier->subtrees[frontier->next].binary_index == children[slot]) {
        Subtree& subtree = frontier->subtrees[frontier->next++];
        subtree.first_block = at.block;
        subtree.first_node = at.node;
        at.block += subtree.measured.block;
        at.node += subtree.measured.node;
        at.half_block_free = subtree.measured.half_block_free;
        at.add_counts(subtree.measured);
        set_child<kWrite>(index, slot, bounds, static_cast<std::uint32_t>(subtree.first_block));
        costs.cost[slot] = node_cost(bounds, subtree.costs);
        continue;
      }
      ChildCosts grandchildren;
      set_child<kWrite>(index, slot, bounds,
                        collapse<kWrite>(children[slot], depth + 1, grandchildren, at, frontier, log));
      costs.cost[slot] = node_cost(bounds, grandchildren);
    }
    return index;
  }

  // The plan's children of a wide node: asked of the plan (and recorded,
  // while measuring into a log), or replayed from the log.
  template <bool kWrite>
  int children_of(std::uint32_t binary_index, std::uint32_t (&children)[Width], ChildrenLog* log) const {
    if (log != nullptr && kWrite) {
      const int count = static_cast<int>(log->entries[log->next]);
      std::copy_n(log->entries.data() + log->next + 1, count, children);
      log->next += 1 + static_cast<std::size_t>(count);
      return count;
    }
    const int count = plan_.children(binary_index, children);
    if (log != nullptr) {
      log->entries.push_back(static_cast<std::uint32_t>(count));
      log->entries.insert(log->entries.end(), children, children + count);
    }
    return count;
  }

  // Grows the blocks to `end` where the walk writes past them (the serial
  // walk; concurrent subtrees write into blocks sized before they start).
  void ensure_blocks(std::size_t end) const {
    if (wide_.blocks.size() < end) wide_.blocks.resize(end);
  }

  template <bool kWrite>
  std::uint32_t new_node(CollapseCursor& at) const {
    const std::size_t first = at.block;
    at.half_block_free = false;
    at.block += WideBvh<Width>::kNodeBlocks;
    const std::size_t node = at.node++;
    if constexpr (kWrite) {
      if (at.block > ChildRef::kLeafBit) throw std::length_error("wide BVH: more than 2^31 blocks of nodes and packs");
      // Zeroed first, padding included (bvh4's node has 16 bytes of it), so
      // that the blocks, and a saved structure's bytes, depend on the tree only.
      WideNode<Width> empty;
      std::memset(&empty, 0, sizeof empty);
      for (int slot = 0; slot < Width; ++slot) {
        for (int axis = 0; axis < 3; ++axis) {
          empty.bounds[axis][slot] = std::numeric_limits<float>::infinity();
          empty.bounds[axis + 3][slot] = -std::numeric_limits<float>::infinity();
        }
        empty.child[slot] = 0;
      }
      ensure_blocks(at.block);
      std::memcpy(wide_.blocks.data() + first, &empty, sizeof empty);
      if (wide_.node_blocks.size() <= node) wide_.node_blocks.resize(node + 1);
      wide_.node_blocks[node] = static_cast<std::uint32_t>(first);
    }
    return static_cast<std::uint32_t>(first);
  }

  WideNode<Width>& node_at(std::uint32_t index) const {
    return *std::launder(reinterpret_cast<WideNode<Width>*>(wide_.blocks.data() + index));
  }

  template <bool kWrite>
  void set_child(std::uint32_t index, int slot, const Aabb& bounds, std::uint32_t ref) const {
    if constexpr (!kWrite) return;
    WideNode<Width>& node = node_at(index);
    for (int axis = 0; axis < 3; ++axis) {
      node.bounds[axis][slot] = bounds.min[axis];
      node.bounds[axis + 3][slot] = bounds.max[axis];
    }
    node.child[slot] = ref;
  }

  // Packs a BVH2 subtree's triangles; `cost` receives the SAH cost of the
  // reference with the box its parent stores for it. A leaf too large for
  // one reference (only when max_depth cut the build short) becomes a
  // subtree of wide nodes over slices of it.
  template <bool kWrite>
  std::uint32_t make_leaf(CollapseCursor& at, std::uint32_t first, std::uint32_t count, unsigned depth,
                          const Aabb& bounds, double& cost) const {
    const std::uint32_t packs = (count + kPackWidth - 1) / kPackWidth;
    if (packs <= ChildRef::kMaxPacksPerLeaf) {
      at.max_depth = std::max(at.max_depth, depth);
      ++at.leaves;
      at.leaf_triangles += count;
      at.max_leaf_triangles = std::max<std::size_t>(at.max_leaf_triangles, count);
      at.packs += packs;
      at.triangle_references += count;
      const double area = bounds.half_area();
      cost = area * triangle_cost_ * double(packs * kPackWidth);
      if (wide_.leaves == WideLeaves::index_packs) return make_index_leaf<kWrite>(at, first, count, packs);
      const std::size_t first_pack = at.block;
      at.block += std::size_t{packs} * WideBvh<Width>::kPackBlocks;
      if constexpr (kWrite) {
        if (first_pack > ChildRef::kMaxFirstPack)
          throw std::length_error("wide BVH: leaves beyond the first 2^27 blocks (4 GB)");
        ensure_blocks(at.block);
        write_vertex_packs(corners_, first, count, packs,
                           std::launder(reinterpret_cast<TrianglePack*>(wide_.blocks.data() + first_pack)));
      }
      return ChildRef::leaf(static_cast<std::uint32_t>(first_pack), packs);
    }
    // Width slices of whole packs; each slice's box is its triangles' padded bounds.
    const std::uint32_t index = new_node<kWrite>(at);
    const std::uint32_t slice = ((packs + Width - 1) / Width) * kPackWidth;
    ChildCosts slices;
    int slot = 0;
    for (std::uint32_t begin = first; begin < first + count; begin += slice, ++slot) {
      const std::uint32_t slice_count = std::min(slice, first + count - begin);
      Aabb slice_bounds;
      for (std::uint32_t i = begin; i < begin + slice_count; ++i) {
        const TriangleVertices tri = corners_(i);
        slice_bounds.extend(tri.v0);
        slice_bounds.extend(tri.v1);
        slice_bounds.extend(tri.v2);
      }
      const Aabb stored = padded_node_bounds(slice_bounds);
      const std::uint32_t ref = make_leaf<kWrite>(at, begin, slice_count, depth + 1, stored, slices.cost[slot]);
      set_child<kWrite>(index, slot, stored, ref);
    }
    slices.count = slot;
    cost = node_cost(bounds, slices);
    return index;
  }

  // A leaf of index packs, from the free half of the last block if the
  // previous leaf left one (ChildRef's first pack counts halves here).
  template <bool kWrite>
  std::uint32_t make_index_leaf(CollapseCursor& at, std::uint32_t first, std::uint32_t count,
                                std::uint32_t packs) const {
    const std::size_t first_half = at.block * 2 - (at.half_block_free ? 1 : 0);
    const std::size_t end_half = first_half + packs;
    at.block = (end_half + 1) / 2;
    at.half_block_free = end_half % 2 != 0;
    if constexpr (kWrite) {
      if (first_half > ChildRef::kMaxFirstPack)
        throw std::length_error("wide BVH: compact leaves beyond the first 2^27 index packs (2 GB)");
      ensure_blocks(at.block);
      auto* halves = std::launder(reinterpret_cast<IndexPack*>(wide_.blocks.data()));
      // The whole of a new block's second half: no triangle, until a leaf takes it.
      if (at.half_block_free)
        new (halves + end_half) IndexPack{{kInvalidPrim, kInvalidPrim, kInvalidPrim, kInvalidPrim}};
      write_index_packs(binary_, first, count, packs, halves + first_half);
    }
    return ChildRef::leaf(static_cast<std::uint32_t>(first_half), packs);
  }

  const Bvh2& binary_;
  LeafCorners corners_;
  WideBvh<Width>& wide_;
  float traversal_cost_, triangle_cost_;
  WideShape& shape_;
  unsigned threads_;
  WideCollapsePlan<Width> plan_;
};

}  // namespace

template <int Width>
WideBvh<Width> collapse_to_wide(const Bvh2& binary, WideLeaves leaves, float traversal_cost, float triangle_cost,
                                WideShape& shape, unsigned threads, const TriangleMesh* mesh) {
  WideBvh<Width> wide;
  wide.leaves = leaves;
  shape = {};
  WideCollapser<Width>(binary, wide, traversal_cost, triangle_cost, shape, threads, mesh).run();
  return wide;
}

template <int Width>
WideBvh<Width> collapse_to_wide(const Bvh2& binary, WideLeaves leaves) {
  WideShape shape;
  return collapse_to_wide<Width>(binary, leaves, 1.0f, 1.0f, shape);
}

template WideBvh<4> collapse_to_wide<4>(const Bvh2&, WideLeaves);
template WideBvh<8> collapse_to_wide<8>(const Bvh2&, WideLeaves);
template WideBvh<4> collapse_to_wide<4>(const Bvh2&, WideLeaves, float, float, WideShape&, unsigned,
                                        const TriangleMesh*);
template WideBvh<8> collapse_to_wide<8>(const Bvh2&, WideLeaves, float, float, WideShape&, unsigned,
                                        const TriangleMesh*);

}  // namespace rtaccel::bvh
