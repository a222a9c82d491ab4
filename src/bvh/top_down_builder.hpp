// The shared skeleton of the top-down builders: take a node's primitives, ask
// a split policy where to cut, recurse. Policies differ only in that choice.
//
// Builds run on oneTBB where BuildOptions::threads allows: large nodes build
// their two subtrees concurrently, and a policy may spread its own pass over
// a large node's primitives (for_each_chunk). The tree is the same for every
// thread count: each node's split is computed from exact unions and counts,
// reordering is serial within a node, and the node array is assembled in the
// same depth-first order the serial build writes. The oneTBB calls live in
// parallel_build.cpp, so this header needs only the standard library.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "build_input.hpp"
#include "huge_pages.hpp"

namespace rtaccel::bvh {

// Node boxes are stored a little larger than their triangles' bounds. The
// float triangle test may report a hit a rounding error outside the exact
// triangle, and so outside its exact box, where naive finds it but the slab
// test rightly misses the box. The pad is 2^-20 of the box's extent (the
// error of Moller-Trumbore on a triangle reaching FLT_MAX was of that order)
// plus FLT_MIN (coordinates near zero, where products underflow: a hit at
// t = -0 on a triangle whose box starts at y = 2^-149, for a ray along y = 0);
// both found by fuzz_build_trace. It is deliberately not relative to the
// coordinates: Embree's watertight test tessellates a sphere at 2e5 from the
// origin into triangles two ulps wide, and a pad of a few ulps there made
// neighbouring boxes overlap and tracing twelve times slower.
inline float pad_outward(float bound, float extent, float direction) {
  const float padded = bound + direction * (extent * 0x1p-20f + std::numeric_limits<float>::min());
  if (std::isfinite(padded)) return padded;
  return direction * std::numeric_limits<float>::max();  // a box reaching FLT_MAX stays finite
}
// The extent is the box's largest, on every axis: a flat box (an
// axis-aligned triangle) gets a pad on its flat axis too, since the triangle
// test's error there is relative to the triangle's size (a ray starting
// 1.5e-12 above a unit triangle's plane and leaving it got t = -0).
inline Aabb padded_node_bounds(const Aabb& bounds) {
  const Vec3f extents = bounds.max - bounds.min;
  const float extent = std::max({extents.x, extents.y, extents.z});
  Aabb padded;
  for (int axis = 0; axis < 3; ++axis) {
    padded.min[axis] = pad_outward(bounds.min[axis], extent, -1.0f);
    padded.max[axis] = pad_outward(bounds.max[axis], extent, +1.0f);
  }
  return padded;
}

// ---------------------------------------------------------------------------
// Parallel building blocks.

// A non-owning reference to a callable: the few calls per build that cross
// into the oneTBB code pass their lambdas through it, with no allocation.
template <class Signature>
class FunctionRef;
template <class Result, class... Args>
class FunctionRef<Result(Args...)> {
 public:
  template <class Callable>
    requires(!std::is_same_v<std::remove_cvref_t<Callable>, FunctionRef>)
  FunctionRef(Callable&& callable)  // NOLINT: implicit, like std::function
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(callable)))),
        call_([](void* object, Args... args) -> Result {
          return (*static_cast<std::remove_reference_t<Callable>*>(object))(std::forward<Args>(args)...);
        }) {}
  Result operator()(Args... args) const { return call_(object_, std::forward<Args>(args)...); }

 private:
  void* object_;
  Result (*call_)(void*, Args...);
};

// Runs body in a oneTBB arena of `threads` threads (0: all hardware threads);
// threads == 1 runs it on the caller. The two functions below, called inside
// body, use the arena's threads; the builders call them only when threads != 1.
void run_build_arena(unsigned threads, FunctionRef<void()> body);
// Runs both and returns when both have finished, concurrently if it can.
void fork_join(FunctionRef<void()> first, FunctionRef<void()> second);
// Calls body(chunk, begin, end) for each chunk [chunk * chunk_size, ...) of
// [0, count), concurrently if it can.
void for_each_chunk(std::size_t count, std::size_t chunk_size,
                    FunctionRef<void(std::size_t, std::size_t, std::size_t)> body);

// Reduces over [0, count) in chunks combined in chunk order: the same result
// for every thread count even where combine is not associative.
template <class T, class Accumulate, class Combine>
T chunked_reduce(std::size_t count, std::size_t chunk_size, const T& identity, Accumulate&& accumulate,
                 Combine&& combine) {
  std::vector<T> partial((count + chunk_size - 1) / chunk_size, identity);
  for_each_chunk(count, chunk_size,
                 [&](std::size_t chunk, std::size_t begin, std::size_t end) { accumulate(partial[chunk], begin, end); });
  T result = identity;
  for (const T& part : partial) combine(result, part);
  return result;
}

// Nodes with more primitives than this spread a pass over them across
// threads (for_each_chunk) in chunks of kParallelChunk; below it the pass is
// too short to share. On uniform:1000000 with 2 threads, thresholds from 16k
// to 256k (and task thresholds from 1k to 16k, below) built equally fast
// within the noise of a shared 2-core machine; on armadillo (52k triangles,
// whose root sat below 64k) 16k built bvh8 in 0.97x the time of 64k, and
// bunny00, refined_elephant and the 1M soups the same.
inline constexpr std::size_t kParallelPassThreshold = std::size_t{1} << 14;
inline constexpr std::size_t kParallelChunk = std::size_t{1} << 14;

// make_build_primitives over the arena's threads where `parallel` and the
// mesh is large (call it inside run_build_arena): the same primitives in
// the same order.
std::vector<BuildPrimitive> make_build_primitives(const TriangleMesh& mesh, bool parallel);

// ---------------------------------------------------------------------------
// Node bounds and splits.

// Partitions `items` in place so that those for which goes_left(item) is
// true come first; returns how many. Branch-free: Lomuto's scheme with an
// unconditional swap (Edelkamp and Weiss 2016, "BlockQuicksort"), since which
// side an item takes is unpredictable near the top of a tree, and a
// mispredicted branch per item costs more than the swap. goes_left sees
// every item once, in order, so it may gather per-side data on the way.
// The builders share it, so that their trees agree item for item.
template <class T, class GoesLeft>
std::size_t partition_branch_free(std::span<T> items, GoesLeft&& goes_left) {
  std::size_t left = 0;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const bool goes = goes_left(items[i]);
    // items[left, i) all go right: swapping i into the first of them keeps
    // them on the right when item i goes right too.
    const T moved = items[i];
    items[i] = items[left];
    items[left] = moved;
    left += goes;
  }
  return left;
}

// What a split policy knows of a node before it splits it.
struct NodeBounds {
  Aabb bounds;     // union of the primitives' boxes
  Aabb centroids;  // box of their centroids: split axes and bins are chosen on these (Wald 2007)
  void extend(const BuildPrimitive& primitive) {
    bounds.extend(primitive.bounds);
    centroids.extend(primitive.centroid());
  }
  void extend(const NodeBounds& other) {
    bounds.extend(other.bounds);
    centroids.extend(other.centroids);
  }
};

// Bounds of the primitives, spread across threads when `parallel` and large.
inline NodeBounds bounds_of(std::span<const BuildPrimitive> primitives, bool parallel) {
  const auto accumulate = [&](NodeBounds& bounds, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) bounds.extend(primitives[i]);
  };
  if (!parallel || primitives.size() <= kParallelPassThreshold) {
    NodeBounds bounds;
    accumulate(bounds, 0, primitives.size());
    return bounds;
  }
  return chunked_reduce(primitives.size(), kParallelChunk, NodeBounds{}, accumulate,
                        [](NodeBounds& into, const NodeBounds& part) { into.extend(part); });
}

// Bounds of the centroids alone, for callers that need no more.
inline Aabb centroid_bounds(std::span<const BuildPrimitive> primitives) {
  Aabb bounds;
  for (const BuildPrimitive& primitive : primitives) bounds.extend(primitive.centroid());
  return bounds;
}

// A policy's answer: the primitives are reordered so that [0, middle) and
// [middle, size) are the two children, whose exact bounds it also reports.
struct NodeSplit {
  std::size_t middle = 0;
  NodeBounds left, right;
};

// The split at `middle` of primitives already reordered, bounds by scanning:
// for policies whose reordering does not yield the children's bounds.
inline NodeSplit split_at(std::span<const BuildPrimitive> primitives, std::size_t middle, bool parallel) {
  return {middle, bounds_of(primitives.first(middle), parallel), bounds_of(primitives.subspan(middle), parallel)};
}

// ---------------------------------------------------------------------------
// The skeleton.

// The skeleton runs a range policy, called as policy(begin, end, bounds,
// parallel) for a node of at least two primitives above the depth limit,
// where [begin, end) is the node's range in the policy's own primitive order
// (which is the leaf order). It either reorders [begin, end) and returns a
// NodeSplit with 0 < middle < end - begin, or returns nullopt to make the
// node a leaf. `parallel` says it may use for_each_chunk and fork_join.
template <class RangePolicy>
class TopDownBuild {
 public:
  // Nodes with more primitives build their two subtrees as concurrent tasks;
  // a subtree at or below it is built serially into one piece (Fragment),
  // copied into place at the end.
  static constexpr std::size_t kTaskThreshold = 4096;

  TopDownBuild(std::size_t count, const RangePolicy& policy, unsigned max_depth, bool parallel)
      : count_(count), policy_(policy), max_depth_(max_depth), parallel_(parallel) {}

  // The whole tree, nodes[0] the root.
  std::vector<Bvh2Node> build(const NodeBounds& root) {
    if (!parallel_ || count_ <= kTaskThreshold) {
      std::vector<Bvh2Node> nodes;
      build_serial(0, count_, root, 0, nodes);
      return nodes;
    }
    const Fragment tree = build_parallel(0, count_, root, 0);
    std::vector<Bvh2Node> nodes;
    resize_on_huge_pages(nodes, tree.size);
    nodes[0] = relocated(tree.nodes[0], 0);
    flatten(tree, 1, nodes);
    return nodes;
  }

 private:
  // A subtree built on its own: nodes[0] is its root, and inner nodes'
  // first_index count from nodes[0]. Where the root's children were built
  // concurrently, nodes holds {root, left child, right child} and the
  // children's descendants follow in their own fragments, left then right:
  // the serial order, where a node's descendants are its child pair, then
  // the left child's descendants, then the right child's.
  struct Fragment {
    std::vector<Bvh2Node> nodes;
    std::unique_ptr<Fragment> left, right;
    std::size_t size = 0;  // nodes in the subtree
  };

  static Bvh2Node relocated(Bvh2Node node, std::size_t shift) {
    if (!node.is_leaf()) node.first_index = static_cast<std::uint32_t>(node.first_index + shift);
    return node;
  }

  static void set_bounds(Bvh2Node& node, const Aabb& bounds) {
    const Aabb stored = padded_node_bounds(bounds);
    node.bounds_min = stored.min;
    node.bounds_max = stored.max;
  }

  std::optional<NodeSplit> choose_split(std::size_t begin, std::size_t end, const NodeBounds& bounds,
                                        unsigned depth) const {
    if (depth >= max_depth_ || end - begin <= 1) return std::nullopt;
    return policy_(begin, end, bounds, parallel_);
  }

  // Appends the subtree of [begin, end) to `out`, its root first.
  void build_serial(std::size_t begin, std::size_t end, const NodeBounds& bounds, unsigned depth,
                    std::vector<Bvh2Node>& out) const {
    struct PendingNode {
      std::size_t node, begin, end;
      unsigned depth;
      NodeBounds bounds;
    };
    const std::size_t root = out.size();
    reserve_on_huge_pages(out, root + 2 * (end - begin) - 1);
    out.emplace_back();
    // Last in, first out, with the left child pushed last: the left subtree
    // is finished before the right one starts, giving depth-first order. It
    // holds at most one pending sibling per level.
    std::vector<PendingNode> pending;
    pending.reserve(std::size_t{max_depth_} + 2);
    pending.push_back({root, begin, end, depth, bounds});
    while (!pending.empty()) {
      const PendingNode task = pending.back();
      pending.pop_back();
      set_bounds(out[task.node], task.bounds.bounds);
      const std::optional<NodeSplit> split = choose_split(task.begin, task.end, task.bounds, task.depth);
      if (!split) {
        out[task.node].first_index = static_cast<std::uint32_t>(task.begin);
        out[task.node].triangle_count = static_cast<std::uint32_t>(task.end - task.begin);
        continue;
      }
      const std::size_t first_child = out.size();
      out[task.node].first_index = static_cast<std::uint32_t>(first_child - root);
      out[task.node].triangle_count = 0;
      out.emplace_back();
      out.emplace_back();
      const std::size_t middle = task.begin + split->middle;
      pending.push_back({first_child + 1, middle, task.end, task.depth + 1, split->right});
      pending.push_back({first_child, task.begin, middle, task.depth + 1, split->left});
    }
  }

  Fragment build_parallel(std::size_t begin, std::size_t end, const NodeBounds& bounds, unsigned depth) const {
    Fragment fragment;
    if (end - begin <= kTaskThreshold) {
      build_serial(begin, end, bounds, depth, fragment.nodes);
      fragment.size = fragment.nodes.size();
      return fragment;
    }
    Bvh2Node root;
    set_bounds(root, bounds.bounds);
    const std::optional<NodeSplit> split = choose_split(begin, end, bounds, depth);
    if (!split) {
      root.first_index = static_cast<std::uint32_t>(begin);
      root.triangle_count = static_cast<std::uint32_t>(end - begin);
      fragment.nodes = {root};
      fragment.size = 1;
      return fragment;
    }
    const std::size_t middle = begin + split->middle;
    fragment.left = std::make_unique<Fragment>();
    fragment.right = std::make_unique<Fragment>();
    fork_join([&] { *fragment.left = build_parallel(begin, middle, split->left, depth + 1); },
              [&] { *fragment.right = build_parallel(middle, end, split->right, depth + 1); });
    // In this fragment's numbering the left descendants start at 3 (after
    // root and pair), where the left fragment's own start at 1; the right
    // ones start after them.
    root.first_index = 1;
    fragment.nodes = {root, relocated(fragment.left->nodes[0], 2),
                      relocated(fragment.right->nodes[0], fragment.left->size + 1)};
    fragment.size = 1 + fragment.left->size + fragment.right->size;
    return fragment;
  }

  // Writes the fragment's descendants (all but its root, which its parent
  // wrote) to out[base, base + size - 1).
  void flatten(const Fragment& fragment, std::size_t base, std::vector<Bvh2Node>& out) const {
    for (std::size_t i = 1; i < fragment.nodes.size(); ++i) out[base + i - 1] = relocated(fragment.nodes[i], base - 1);
    if (!fragment.left) return;
    fork_join([&] { flatten(*fragment.left, base + 2, out); },
              [&] { flatten(*fragment.right, base + fragment.left->size + 1, out); });
  }

  std::size_t count_;
  const RangePolicy& policy_;
  unsigned max_depth_;
  bool parallel_;
};

// Fills bvh.triangle_ids (and with corners_and_ids bvh.triangles) from the
// builder's final primitive order, which is the leaf order, spread across
// threads when `parallel` and large.
inline void store_leaf_order(const TriangleMesh& mesh, std::span<const BuildPrimitive> leaf_order, bool parallel,
                             Bvh2& bvh, LeafData leaf_data = LeafData::corners_and_ids) {
  const bool corners = leaf_data == LeafData::corners_and_ids;
  if (corners) resize_on_huge_pages(bvh.triangles, leaf_order.size());
  resize_on_huge_pages(bvh.triangle_ids, leaf_order.size());
  const auto store = [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const std::uint32_t id = leaf_order[i].triangle_id;
      if (corners) bvh.triangles[i] = mesh.vertices(id);
      bvh.triangle_ids[i] = id;
    }
  };
  if (parallel && leaf_order.size() > kParallelPassThreshold) {
    for_each_chunk(leaf_order.size(), kParallelChunk, store);
  } else {
    store(0, 0, leaf_order.size());
  }
}

// Builds the tree over `primitives`, which it reorders into leaf order, with
// `threads` threads (see BuildOptions::threads) and a split policy over
// primitive spans, called as policy(primitives, node_bounds, parallel) for
// the node's primitives and otherwise as a range policy: it reorders the
// span in place. The builders see boxes and centroids only, so the same
// policies build a mesh's tree, a scene's top level over instance boxes and
// a tree over a user's own primitives. Calls after_build(parallel) inside the
// build's thread arena once the nodes are done.
template <class SplitPolicy, class AfterBuild>
std::vector<Bvh2Node> build_top_down(std::span<BuildPrimitive> primitives, unsigned max_depth, unsigned threads,
                                     const SplitPolicy& policy, AfterBuild&& after_build) {
  std::vector<Bvh2Node> nodes;
  if (primitives.empty()) return nodes;
  const bool parallel = threads != 1;
  const auto range_policy = [&](std::size_t begin, std::size_t end, const NodeBounds& bounds, bool parallel_node) {
    return policy(primitives.subspan(begin, end - begin), bounds, parallel_node);
  };
  run_build_arena(threads, [&] {
    TopDownBuild build(primitives.size(), range_policy, max_depth, parallel);
    nodes = build.build(bounds_of(primitives, parallel));
    after_build(parallel);
  });
  return nodes;
}

// Builds the tree over the mesh's valid triangles.
template <class SplitPolicy>
Bvh2 build_top_down(const TriangleMesh& mesh, unsigned max_depth, unsigned threads, const SplitPolicy& policy,
                    LeafData leaf_data = LeafData::corners_and_ids) {
  std::vector<BuildPrimitive> primitives;
  run_build_arena(threads, [&] { primitives = make_build_primitives(mesh, threads != 1); });
  Bvh2 bvh;
  bvh.nodes = build_top_down(std::span<BuildPrimitive>(primitives), max_depth, threads, policy,
                             [&](bool parallel) { store_leaf_order(mesh, primitives, parallel, bvh, leaf_data); });
  return bvh;
}

// Builds the tree over boxes: the valid ones (neither empty nor non-finite)
// become primitives, box index as their id; leaf_order receives the ids in
// leaf order (a leaf's first_index and count index it).
template <class SplitPolicy>
std::vector<Bvh2Node> build_top_down(std::span<const Aabb> boxes, unsigned max_depth, unsigned threads,
                                     const SplitPolicy& policy, std::vector<std::uint32_t>& leaf_order) {
  std::vector<BuildPrimitive> primitives = make_build_primitives(boxes);
  std::vector<Bvh2Node> nodes =
      build_top_down(std::span<BuildPrimitive>(primitives), max_depth, threads, policy, [](bool) {});
  leaf_order.resize(primitives.size());
  for (std::size_t i = 0; i < primitives.size(); ++i) leaf_order[i] = primitives[i].triangle_id;
  return nodes;
}

}  // namespace rtaccel::bvh
