// Bottom-up refit of the binary and wide trees: each node's box is the
// padded union of the exact bounds of the triangles below it, which is what
// the builders store, so a refit tree is a valid tree for the new positions.
// The recursion carries exact (unpadded) bounds upward; padding is applied
// once per stored box, never to a box already padded.
#include <new>

#include "rtaccel/bvh/refit.hpp"
#include "top_down_builder.hpp"

namespace rtaccel::bvh {

namespace {

// Trees with fewer triangles refit on one thread: below this the tasks cost
// more than they save. Subtrees above kParallelDepth levels become tasks.
constexpr std::size_t kParallelRefitTriangles = std::size_t{1} << 15;
constexpr unsigned kParallelDepth = 6;

void extend_by(Aabb& bounds, const TriangleVertices& tri) {
  bounds.extend(tri.v0);
  bounds.extend(tri.v1);
  bounds.extend(tri.v2);
}

class Bvh2Refitter {
 public:
  Bvh2Refitter(Bvh2& bvh, const TriangleMesh& mesh, bool parallel) : bvh_(bvh), mesh_(mesh), parallel_(parallel) {}

  Aabb refit_subtree(std::uint32_t index, unsigned depth) {
    Bvh2Node& node = bvh_.nodes[index];
    Aabb exact;
    if (node.is_leaf()) {
      for (std::uint32_t i = node.first_index; i < node.first_index + node.triangle_count; ++i) {
        bvh_.triangles[i] = mesh_.vertices(bvh_.triangle_ids[i]);
        extend_by(exact, bvh_.triangles[i]);
      }
    } else {
      const std::uint32_t left = node.first_index, right = node.first_index + 1;
      Aabb left_bounds, right_bounds;
      if (parallel_ && depth < kParallelDepth) {
        fork_join([&] { left_bounds = refit_subtree(left, depth + 1); },
                  [&] { right_bounds = refit_subtree(right, depth + 1); });
      } else {
        left_bounds = refit_subtree(left, depth + 1);
        right_bounds = refit_subtree(right, depth + 1);
      }
      exact = left_bounds;
      exact.extend(right_bounds);
    }
    const Aabb stored = padded_node_bounds(exact);
    node.bounds_min = stored.min;
    node.bounds_max = stored.max;
    return exact;
  }

 private:
  Bvh2& bvh_;
  const TriangleMesh& mesh_;
  bool parallel_;
};

template <int Width>
class WideRefitter {
 public:
  WideRefitter(WideBvh<Width>& bvh, const TriangleMesh& mesh, bool parallel)
      : bvh_(bvh), mesh_(mesh), parallel_(parallel) {}

  Aabb refit_node(std::uint32_t ref, unsigned depth) {
    WideNode<Width>& node = *std::launder(reinterpret_cast<WideNode<Width>*>(bvh_.blocks.data() + ref));
    Aabb child_bounds[Width];
    const auto refit_slot = [&](int slot) {
      const std::uint32_t child = node.child[slot];
      child_bounds[slot] = ChildRef::is_leaf(child) ? refit_leaf(child) : refit_node(child, depth + 1);
    };
    int used[Width];
    int used_count = 0;
    for (int slot = 0; slot < Width; ++slot)
      if (!(node.bounds[0][slot] > node.bounds[3][slot])) used[used_count++] = slot;  // an unused slot is empty
    if (parallel_ && depth < kParallelDepth / 2) {
      for_each_chunk(static_cast<std::size_t>(used_count), 1,
                     [&](std::size_t, std::size_t begin, std::size_t) { refit_slot(used[begin]); });
    } else {
      for (int i = 0; i < used_count; ++i) refit_slot(used[i]);
    }
    Aabb exact;
    for (int i = 0; i < used_count; ++i) {
      const int slot = used[i];
      const Aabb stored = padded_node_bounds(child_bounds[slot]);
      for (int axis = 0; axis < 3; ++axis) {
        node.bounds[axis][slot] = stored.min[axis];
        node.bounds[axis + 3][slot] = stored.max[axis];
      }
      exact.extend(child_bounds[slot]);
    }
    return exact;
  }

 private:
  Aabb refit_leaf(std::uint32_t ref) {
    Aabb exact;
    for (std::uint32_t p = 0; p < ChildRef::pack_count(ref); ++p) {
      TrianglePack& pack = *std::launder(reinterpret_cast<TrianglePack*>(
          bvh_.blocks.data() + ChildRef::first_pack(ref) + p * WideBvh<Width>::kPackBlocks));
      for (int lane = 0; lane < kPackWidth; ++lane) {
        if (pack.id[lane] == kInvalidPrim) continue;
        const TriangleVertices tri = mesh_.vertices(pack.id[lane]);
        for (int axis = 0; axis < 3; ++axis) {
          pack.v0[axis][lane] = tri.v0[axis];
          pack.v1[axis][lane] = tri.v1[axis];
          pack.v2[axis][lane] = tri.v2[axis];
        }
        extend_by(exact, tri);
      }
    }
    return exact;
  }

  WideBvh<Width>& bvh_;
  const TriangleMesh& mesh_;
  bool parallel_;
};

}  // namespace

void refit(Bvh2& bvh, const TriangleMesh& mesh, unsigned threads) {
  if (bvh.nodes.empty()) return;
  const bool parallel = threads != 1 && bvh.triangles.size() >= kParallelRefitTriangles;
  Bvh2Refitter refitter(bvh, mesh, parallel);
  if (!parallel) {
    refitter.refit_subtree(0, 0);
    return;
  }
  run_build_arena(threads, [&] { refitter.refit_subtree(0, 0); });
}

template <int Width>
void refit(WideBvh<Width>& bvh, const TriangleMesh& mesh, unsigned threads) {
  if (bvh.empty()) return;
  const bool parallel = threads != 1 && bvh.triangle_references >= kParallelRefitTriangles;
  WideRefitter<Width> refitter(bvh, mesh, parallel);
  if (!parallel) {
    refitter.refit_node(0, 0);
    return;
  }
  run_build_arena(threads, [&] { refitter.refit_node(0, 0); });
}

template void refit<4>(WideBvh<4>&, const TriangleMesh&, unsigned);
template void refit<8>(WideBvh<8>&, const TriangleMesh&, unsigned);

}  // namespace rtaccel::bvh
