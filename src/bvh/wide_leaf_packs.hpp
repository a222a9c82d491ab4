// The collapse's leaves: the triangles of a BVH2 leaf, in leaf order, as
// the wide BVH's packs of four (TrianglePack or IndexPack).
#pragma once

#include <cstddef>
#include <cstdint>

#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::bvh {

// The corners of the triangle at leaf-order position i: the BVH2's copy,
// or the mesh's, read through its id (mesh null: the BVH2 has the copy).
// The leaves are packed in leaf order, so the mesh's corners of the
// triangles a little further on are prefetched (their index triple first,
// then the corners it names): in a soup whose triangles are stored in no
// spatial order each is a miss.
struct LeafCorners {
  const Bvh2& binary;
  const TriangleMesh* mesh;

  TriangleVertices operator()(std::uint32_t i) const {
    if (mesh == nullptr) return binary.triangles[i];
    const std::size_t count = binary.triangle_ids.size();
    if (i + 2 * kPrefetchAhead < count) __builtin_prefetch(&mesh->indices[binary.triangle_ids[i + 2 * kPrefetchAhead]]);
    if (i + kPrefetchAhead < count)
      for (const std::uint32_t vertex : mesh->indices[binary.triangle_ids[i + kPrefetchAhead]])
        __builtin_prefetch(&mesh->positions[vertex]);
    return mesh->vertices(binary.triangle_ids[i]);
  }
  static constexpr std::size_t kPrefetchAhead = 16;
};

// Leaf-order triangles [first, first + count) as `packs` vertex packs at
// `out`; unused lanes hold kInvalidPrim.
inline void write_vertex_packs(const LeafCorners& corners, std::uint32_t first, std::uint32_t count,
                               std::uint32_t packs, TrianglePack* out) {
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
      pack.id[lane] = corners.binary.triangle_ids[i];
    }
    new (out + p) TrianglePack(pack);
  }
}

// The same triangles' ids as `packs` index packs at `out`.
inline void write_index_packs(const Bvh2& binary, std::uint32_t first, std::uint32_t count, std::uint32_t packs,
                              IndexPack* out) {
  for (std::uint32_t p = 0; p < packs; ++p) {
    IndexPack pack;
    for (int lane = 0; lane < kPackWidth; ++lane) {
      const std::uint32_t i = first + p * kPackWidth + static_cast<std::uint32_t>(lane);
      pack.id[lane] = i < first + count ? binary.triangle_ids[i] : kInvalidPrim;
    }
    new (out + p) IndexPack(pack);
  }
}

}  // namespace rtaccel::bvh
