// Refitting: a built tree follows its mesh's moving vertices without a new
// build. The topology (which triangles sit in which leaf) stays; every leaf's
// triangle copies are read again from the mesh and every node box becomes the
// padded union of its triangles, bottom up, so a refitted tree keeps the
// invariant a fresh build has (padded_node_bounds over the exact bounds) and
// returns exactly the hits a fresh build over the same leaves would.
//
// What refitting cannot keep is quality: boxes of triangles that move apart
// grow and overlap, and the SAH cost rises (Kopta et al. 2012, "Fast, effective
// BVH updates for animated scenes"; Bittner and Meister 2015 measured refitted
// trees losing up to 5.4x). The scene's rebuild policy watches that cost.
//
// A spatial-split tree cannot be refitted: its leaves hold clipped references
// whose boxes are not their triangles' boxes.
#pragma once

#include <cstdint>
#include <span>

#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::bvh {

// Whether `mesh` has the triangles a structure was built on: the same
// triangle count, the same number of valid triangles, and every triangle the
// structure holds still valid (a triangle that became degenerate or
// non-finite must leave the structure, one that became valid must enter it:
// both need a rebuild). for_each_id(visit) calls visit(id) for every triangle
// the structure holds. Allocates nothing.
template <class ForEachId>
bool holds_same_valid_triangles(const TriangleMesh& mesh, std::size_t built_triangle_count,
                                std::size_t built_valid_triangles, ForEachId&& for_each_id) {
  if (mesh.triangle_count() != built_triangle_count) return false;
  if (mesh.count_valid() != built_valid_triangles) return false;
  bool all_valid = true;
  for_each_id([&](std::uint32_t id) {
    all_valid = all_valid && id < mesh.triangle_count() && mesh.classify(id) == TriangleFlag::valid;
  });
  return all_valid;
}

// Refits in place to the mesh's current vertex positions. The mesh must pass
// holds_same_valid_triangles for the tree's triangle ids (the caller checks;
// this does not). Large trees are refitted on `threads` threads (see
// BuildOptions::threads); allocates nothing beyond oneTBB's tasks.
void refit(Bvh2& bvh, const TriangleMesh& mesh, unsigned threads);
template <int Width>
void refit(WideBvh<Width>& bvh, const TriangleMesh& mesh, unsigned threads);

// Calls visit(id) for each triangle a wide tree holds (its used pack lanes).
template <int Width, class Visit>
void for_each_triangle_id(const WideBvh<Width>& bvh, Visit&& visit) {
  for (const std::uint32_t node_block : bvh.node_blocks) {
    const WideNode<Width>& node = bvh.node(node_block);
    for (int slot = 0; slot < Width; ++slot) {
      const std::uint32_t ref = node.child[slot];
      if (!ChildRef::is_leaf(ref) || node.bounds[0][slot] > node.bounds[3][slot]) continue;
      for (std::uint32_t p = 0; p < ChildRef::pack_count(ref); ++p) {
        const std::uint32_t* ids = bvh.pack_ids(ChildRef::first_pack(ref), p);
        for (int lane = 0; lane < kPackWidth; ++lane)
          if (ids[lane] != kInvalidPrim) visit(ids[lane]);
      }
    }
  }
}

}  // namespace rtaccel::bvh
