// Reinsertion optimisation of a built binary BVH (Bittner, Hapala and Havran
// 2013, "Fast insertion-based optimization of bounding volume hierarchies";
// the batched parallel form of Meister and Bittner 2018, as madmann91/bvh and
// tinybvh apply it after their builders).
//
// A subtree is cut out of the tree (its parent disappears, its sibling takes
// the parent's place) and put back as the sibling of the node where that
// lowers the surface area of the inner nodes most: the SAH's node term, the
// only one a move changes, since the leaves stay as they are. Each round
// takes the largest nodes by area, finds the best place for each one
// concurrently (a branch-and-bound search up the path to the root and down
// into each sibling subtree), then applies the best moves that touch
// disjoint nodes, one after another, refitting the two paths each move
// changes. The tree keeps its nodes, leaves and triangles; its inner boxes
// become the unions of their children's.
#pragma once

#include <cstddef>

#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

struct ReinsertionOptions {
  // Nodes tried per round: this fraction of the tree, the largest by area.
  float batch_fraction = 0.05f;
  unsigned rounds = 3;
  // No move may put a leaf deeper than this (the builders' max_depth).
  unsigned max_depth = 64;
  unsigned threads = 0;  // 0: all hardware threads
};

struct ReinsertionResult {
  std::size_t moves = 0;              // subtrees moved
  double inner_area_before = 0, inner_area_after = 0;  // sum of inner nodes' half areas
};

// Optimises `bvh` in place; afterwards its nodes are depth-first again with
// each subtree's triangles contiguous, as a builder leaves them. The result
// is the same for every thread count. A tree of fewer than three nodes, or
// whose root box has no finite area, is left as it is.
ReinsertionResult optimize_by_reinsertion(Bvh2& bvh, const ReinsertionOptions& options);

}  // namespace rtaccel::bvh
