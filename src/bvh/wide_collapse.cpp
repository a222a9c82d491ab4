// BVH2 -> wide BVH collapse, and the wide tree's SAH cost.
#include <algorithm>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

#include "collapse_plan.hpp"
#include "huge_pages.hpp"
#include "top_down_builder.hpp"
#include "wide_shape.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"

namespace rtaccel::bvh {

namespace {

template <int Width>
class WideCollapser {
 public:
  WideCollapser(const Bvh2& binary, WideBvh<Width>& wide, float traversal_cost, float triangle_cost,
                WideShape& shape, unsigned threads, const TriangleMesh* mesh)
      : binary_(binary),
        mesh_(binary.triangles.size() == binary.triangle_ids.size() ? nullptr : mesh),
        wide_(wide),
        traversal_cost_(traversal_cost),
        triangle_cost_(triangle_cost),
        shape_(shape),
        plan_(binary, traversal_cost, triangle_cost, threads) {}

  void run() {
    if (binary_.nodes.empty()) return;
    if (binary_.triangles.size() != binary_.triangle_ids.size() && mesh_ == nullptr)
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
    // The root becomes the wide root's only child when it is a leaf, so
    // the kernel always starts at a node.
    ChildCosts root_costs;
    if (plan_.root_is_leaf()) {
      const std::uint32_t root = new_node();
      const Aabb bounds = binary_.nodes[0].bounds();
      root_costs.count = 1;
      set_child(root, 0, bounds, make_leaf(plan_.first(0), plan_.triangles(0), 1, bounds, root_costs.cost[0]));
    } else {
      collapse(0, 0, root_costs);
    }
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

  // Creates the wide node for the inner BVH2 node `binary_index`, then its
  // subtrees, in depth-first order; returns its index, with its children's
  // SAH costs in `costs`.
  std::uint32_t collapse(std::uint32_t binary_index, unsigned depth, ChildCosts& costs) {
    wide_.max_depth = std::max(wide_.max_depth, depth);
    std::uint32_t children[Width];
    const int count = plan_.children(binary_index, children);
    const std::uint32_t index = new_node();
    // Leaves first, so that their packs follow this node in memory; then
    // the inner children's subtrees.
    costs.count = count;
    for (int slot = 0; slot < count; ++slot) {
      if (!plan_.is_leaf(children[slot])) continue;
      const Aabb bounds = binary_.nodes[children[slot]].bounds();
      set_child(index, slot, bounds,
                make_leaf(plan_.first(children[slot]), plan_.triangles(children[slot]), depth + 1, bounds,
                          costs.cost[slot]));
    }
    for (int slot = 0; slot < count; ++slot) {
      if (plan_.is_leaf(children[slot])) continue;
      const Aabb bounds = binary_.nodes[children[slot]].bounds();
      ChildCosts grandchildren;
      set_child(index, slot, bounds, collapse(children[slot], depth + 1, grandchildren));
      costs.cost[slot] = node_cost(bounds, grandchildren);
    }
    return index;
  }

  std::uint32_t new_node() {
    const std::size_t first = wide_.blocks.size();
    if (first + WideBvh<Width>::kNodeBlocks > ChildRef::kLeafBit)
      throw std::length_error("wide BVH: more than 2^31 blocks of nodes and packs");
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
    half_block_free_ = false;
    wide_.blocks.resize(first + WideBvh<Width>::kNodeBlocks);
    std::memcpy(wide_.blocks.data() + first, &empty, sizeof empty);
    const auto index = static_cast<std::uint32_t>(first);
    wide_.node_blocks.push_back(index);
    return index;
  }

  WideNode<Width>& node_at(std::uint32_t index) {
    return *std::launder(reinterpret_cast<WideNode<Width>*>(wide_.blocks.data() + index));
  }

  void set_child(std::uint32_t index, int slot, const Aabb& bounds, std::uint32_t ref) {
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
  std::uint32_t make_leaf(std::uint32_t first, std::uint32_t count, unsigned depth, const Aabb& bounds,
                          double& cost) {
    const std::uint32_t packs = (count + kPackWidth - 1) / kPackWidth;
    if (packs <= ChildRef::kMaxPacksPerLeaf) {
      wide_.max_depth = std::max(wide_.max_depth, depth);
      ++shape_.leaves;
      shape_.leaf_triangles += count;
      shape_.max_leaf_triangles = std::max<std::size_t>(shape_.max_leaf_triangles, count);
      const double area = bounds.half_area();
      cost = area * triangle_cost_ * double(packs * kPackWidth);
      if (wide_.leaves == WideLeaves::index_packs) return make_index_leaf(first, count, packs);
      const auto first_pack = static_cast<std::uint32_t>(wide_.blocks.size());
      if (wide_.blocks.size() > ChildRef::kMaxFirstPack)
        throw std::length_error("wide BVH: leaves beyond the first 2^27 blocks (4 GB)");
      for (std::uint32_t p = 0; p < packs; ++p) {
        TrianglePack pack{};
        for (int lane = 0; lane < kPackWidth; ++lane) {
          const std::uint32_t i = first + p * kPackWidth + static_cast<std::uint32_t>(lane);
          if (i >= first + count) {
            pack.id[lane] = kInvalidPrim;
            continue;
          }
          const TriangleVertices tri = corners(i);
          for (int axis = 0; axis < 3; ++axis) {
            pack.v0[axis][lane] = tri.v0[axis];
            pack.v1[axis][lane] = tri.v1[axis];
            pack.v2[axis][lane] = tri.v2[axis];
          }
          pack.id[lane] = binary_.triangle_ids[i];
          ++wide_.triangle_references;
        }
        const std::size_t at = wide_.blocks.size();
        wide_.blocks.resize(at + WideBvh<Width>::kPackBlocks);
        new (wide_.blocks.data() + at) TrianglePack(pack);
        ++wide_.pack_count;
      }
      return ChildRef::leaf(first_pack, packs);
    }
    // Width slices of whole packs; each slice's box is its triangles' padded bounds.
    const std::uint32_t index = new_node();
    const std::uint32_t slice = ((packs + Width - 1) / Width) * kPackWidth;
    ChildCosts slices;
    int slot = 0;
    for (std::uint32_t begin = first; begin < first + count; begin += slice, ++slot) {
      const std::uint32_t slice_count = std::min(slice, first + count - begin);
      Aabb slice_bounds;
      for (std::uint32_t i = begin; i < begin + slice_count; ++i) {
        const TriangleVertices tri = corners(i);
        slice_bounds.extend(tri.v0);
        slice_bounds.extend(tri.v1);
        slice_bounds.extend(tri.v2);
      }
      const Aabb stored = padded_node_bounds(slice_bounds);
      const std::uint32_t ref = make_leaf(begin, slice_count, depth + 1, stored, slices.cost[slot]);
      set_child(index, slot, stored, ref);
    }
    slices.count = slot;
    cost = node_cost(bounds, slices);
    return index;
  }

  // The corners of the triangle at leaf-order position i: the BVH2's copy,
  // or the mesh's, read through its id. The leaves are packed in leaf order,
  // so the mesh's corners of the triangles a little further on are
  // prefetched (their index triple first, then the corners it names): in a
  // soup whose triangles are stored in no spatial order each is a miss.
  TriangleVertices corners(std::uint32_t i) const {
    if (mesh_ == nullptr) return binary_.triangles[i];
    const std::size_t count = binary_.triangle_ids.size();
    if (i + 2 * kPrefetchAhead < count)
      __builtin_prefetch(&mesh_->indices[binary_.triangle_ids[i + 2 * kPrefetchAhead]]);
    if (i + kPrefetchAhead < count)
      for (const std::uint32_t vertex : mesh_->indices[binary_.triangle_ids[i + kPrefetchAhead]])
        __builtin_prefetch(&mesh_->positions[vertex]);
    return mesh_->vertices(binary_.triangle_ids[i]);
  }
  static constexpr std::size_t kPrefetchAhead = 16;

  // A leaf of index packs, from the free half of the last block if the
  // previous leaf left one (ChildRef's first pack counts halves here).
  std::uint32_t make_index_leaf(std::uint32_t first, std::uint32_t count, std::uint32_t packs) {
    const std::size_t first_half = wide_.blocks.size() * 2 - (half_block_free_ ? 1 : 0);
    if (first_half > ChildRef::kMaxFirstPack)
      throw std::length_error("wide BVH: compact leaves beyond the first 2^27 index packs (2 GB)");
    const std::size_t end_half = first_half + packs;
    wide_.blocks.resize((end_half + 1) / 2);
    half_block_free_ = end_half % 2 != 0;
    auto* halves = std::launder(reinterpret_cast<IndexPack*>(wide_.blocks.data()));
    // The whole of a new block's second half: no triangle, until a leaf takes it.
    if (half_block_free_) new (halves + end_half) IndexPack{{kInvalidPrim, kInvalidPrim, kInvalidPrim, kInvalidPrim}};
    for (std::uint32_t p = 0; p < packs; ++p) {
      IndexPack pack;
      for (int lane = 0; lane < kPackWidth; ++lane) {
        const std::uint32_t i = first + p * kPackWidth + static_cast<std::uint32_t>(lane);
        pack.id[lane] = i < first + count ? binary_.triangle_ids[i] : kInvalidPrim;
        wide_.triangle_references += i < first + count;
      }
      new (halves + first_half + p) IndexPack(pack);
    }
    wide_.pack_count += packs;
    return ChildRef::leaf(static_cast<std::uint32_t>(first_half), packs);
  }

  const Bvh2& binary_;
  const TriangleMesh* mesh_;  // null: the corners are binary_.triangles
  WideBvh<Width>& wide_;
  float traversal_cost_, triangle_cost_;
  WideShape& shape_;
  bool half_block_free_ = false;  // index packs: the last block's second half holds no pack yet
  WideCollapsePlan<Width> plan_;
};

template <int Width>
double sah_cost_of(const WideBvh<Width>& bvh, std::uint32_t ref, const Aabb& bounds, float traversal_cost,
                   float triangle_cost) {
  const double area = bounds.half_area();
  // A leaf costs its packs' lanes, full or not: each pack is one test of
  // kPackWidth triangles, as the builder's pack-costed SAH counts them.
  if (ChildRef::is_leaf(ref)) return area * triangle_cost * double(ChildRef::pack_count(ref) * kPackWidth);
  const WideNode<Width>& node = bvh.node(ref);
  double cost = area * traversal_cost;
  for (int slot = 0; slot < Width; ++slot) {
    const Aabb child = node.child_bounds(slot);
    if (child.is_empty()) continue;
    cost += sah_cost_of(bvh, node.child[slot], child, traversal_cost, triangle_cost);
  }
  return cost;
}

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

template <int Width>
WideShape measure_wide_shape(const WideBvh<Width>& bvh, float traversal_cost, float triangle_cost) {
  WideShape shape;
  for (std::uint32_t node_block : bvh.node_blocks) {
    const WideNode<Width>& node = bvh.node(node_block);
    for (int slot = 0; slot < Width; ++slot) {
      if (!ChildRef::is_leaf(node.child[slot]) || node.child_bounds(slot).is_empty()) continue;
      const std::size_t triangles = bvh.leaf_triangles(node.child[slot]);
      ++shape.leaves;
      shape.leaf_triangles += triangles;
      shape.max_leaf_triangles = std::max(shape.max_leaf_triangles, triangles);
    }
  }
  shape.sah_cost = wide_sah_cost(bvh, traversal_cost, triangle_cost);
  return shape;
}

template <int Width>
double wide_sah_cost(const WideBvh<Width>& bvh, float traversal_cost, float triangle_cost) {
  if (bvh.empty()) return 0.0;
  const Aabb root = bvh.bounds();
  const double root_area = root.half_area();
  if (!(root_area > 0)) return 0.0;
  return sah_cost_of(bvh, 0, root, traversal_cost, triangle_cost) / root_area;
}

template WideBvh<4> collapse_to_wide<4>(const Bvh2&, WideLeaves);
template WideBvh<8> collapse_to_wide<8>(const Bvh2&, WideLeaves);
template WideBvh<4> collapse_to_wide<4>(const Bvh2&, WideLeaves, float, float, WideShape&, unsigned,
                                        const TriangleMesh*);
template WideBvh<8> collapse_to_wide<8>(const Bvh2&, WideLeaves, float, float, WideShape&, unsigned,
                                        const TriangleMesh*);
template WideShape measure_wide_shape<4>(const WideBvh<4>&, float, float);
template WideShape measure_wide_shape<8>(const WideBvh<8>&, float, float);
template double wide_sah_cost<4>(const WideBvh<4>&, float, float);
template double wide_sah_cost<8>(const WideBvh<8>&, float, float);

}  // namespace rtaccel::bvh
