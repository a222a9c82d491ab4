// Wide BVHs (bvh4, bvh8): a binary BVH collapsed into nodes of up to 4 or 8
// children (Wald, Benthin and Boulos 2008, "Getting rid of packets"), laid out
// so that one SIMD instruction tests a ray against every child box, with
// leaves of triangles packed four to a SIMD test.
//
// The layout is plain data, like Bvh2; the queries run a SIMD kernel chosen
// once by CPU detection (see WideIsa), so one binary runs on any x86-64.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "rtaccel/bvh/bvh2.hpp"
#include "rtaccel/geometry.hpp"

namespace rtaccel::bvh {

// Triangles a pack holds: one SSE register per coordinate. Eight-wide packs
// would halve the leaf tests on AVX2 but waste lanes: a SAH leaf holds 1-8
// triangles, most often 2-4.
inline constexpr int kPackWidth = 4;

// Four triangles, coordinates in structure-of-arrays order. The vertices are
// stored exactly as the mesh holds them: the watertight test needs the
// original coordinates (edges precomputed as v1 - v0 would round differently
// in the two triangles that share them). An unused lane has id kInvalidPrim.
struct alignas(32) TrianglePack {
  float v0[3][kPackWidth];  // [axis][lane]
  float v1[3][kPackWidth];
  float v2[3][kPackWidth];
  std::uint32_t id[kPackWidth];  // triangle index in the mesh

  TriangleVertices vertices(int lane) const {
    return {{v0[0][lane], v0[1][lane], v0[2][lane]},
            {v1[0][lane], v1[1][lane], v1[2][lane]},
            {v2[0][lane], v2[1][lane], v2[2][lane]}};
  }
};
static_assert(sizeof(TrianglePack) == 160);

// The compact layout's leaf pack: four triangle ids, two packs to a 32-byte
// block. The kernel reads each triangle's corners from the mesh (its index
// triples, then its positions) into a TrianglePack and runs the same test,
// so the answers are the same to the bit; what it costs is those loads.
// A leaf of index packs starts at any 16-byte half of a block: its
// ChildRef's first pack counts halves, not blocks, so that the leaves of a
// node follow each other without a gap (most leaves are one pack).
struct IndexPack {
  std::uint32_t id[kPackWidth];  // kInvalidPrim in an unused lane
};
static_assert(sizeof(IndexPack) == 16);

// Where the leaves' triangles live. vertex_packs: copied into the tree, four
// to a TrianglePack (the fast layout). index_packs: only their ids, four to
// an IndexPack, the corners read from the mesh at every test (the compact
// layout: about a third of the bytes, see docs/wide-bvh.md).
enum class WideLeaves : std::uint8_t { vertex_packs, index_packs };

// A reference to a child: the first block of a wide node, or of a leaf's
// packs (see WideBvh::blocks). A leaf is
// kLeafBit | (pack_count - 1) << kPackCountShift | first_block.
struct ChildRef {
  static constexpr std::uint32_t kLeafBit = 0x80000000u;
  static constexpr int kPackCountShift = 27;
  static constexpr std::uint32_t kMaxPacksPerLeaf = 16;
  static constexpr std::uint32_t kMaxFirstPack = (1u << kPackCountShift) - 1;

  static constexpr bool is_leaf(std::uint32_t ref) { return (ref & kLeafBit) != 0; }
  static constexpr std::uint32_t first_pack(std::uint32_t ref) { return ref & kMaxFirstPack; }
  static constexpr std::uint32_t pack_count(std::uint32_t ref) { return ((ref >> kPackCountShift) & 15u) + 1; }
  static constexpr std::uint32_t leaf(std::uint32_t first, std::uint32_t count) {
    return kLeafBit | ((count - 1) << kPackCountShift) | first;
  }
};

// Child boxes in structure-of-arrays order, rows {min x, min y, min z, max x,
// max y, max z}, so that the slab test's near and far planes are chosen per
// ray by row (the octant trick of BoxTestRay). An unused slot holds an empty
// box (min +inf, max -inf), which every ray misses, so the kernel needs no
// child count.
template <int Width>
struct alignas(32) WideNode {
  float bounds[6][Width];
  std::uint32_t child[Width];

  // The box of one slot (empty for an unused one).
  Aabb child_bounds(int slot) const {
    return {{bounds[0][slot], bounds[1][slot], bounds[2][slot]}, {bounds[3][slot], bounds[4][slot], bounds[5][slot]}};
  }

  static constexpr int width = Width;
};
static_assert(sizeof(WideNode<4>) == 128 && sizeof(WideNode<8>) == 224);

// Which kernel traces a wide BVH. "auto" picks the widest the CPU has.
// avx512 needs AVX-512 F, DQ, VL and BW.
enum class WideIsa { portable, avx2, avx512 };
const char* to_string(WideIsa isa);
bool cpu_has_avx2();
bool cpu_has_avx512();
// "auto", "portable", "avx2" or "avx512"; throws InvalidOptions for anything
// else, or for a kernel this CPU (or build) lacks.
WideIsa resolve_wide_isa(const std::string& name);

// The kernels' stacks: each level of the tree pushes at most Width - 1
// pending children. A built tree is no deeper than its BVH2 (max_depth <=
// 64) plus the few levels that split a leaf too large for one reference; a
// loaded one is checked against this (wide_serialize.hpp).
inline constexpr int kWideStackLevels = 96;

// std::allocator, except that growing a vector leaves trivial elements
// unwritten instead of zeroing them: the collapse sizes the whole tree's
// blocks, then its threads write (and first touch) their own parts; zeroing
// them first would be one thread's pass over all of it.
template <class T>
struct BlockAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = BlockAllocator<U>;
  };
  BlockAllocator() = default;
  template <class U>
  BlockAllocator(const BlockAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* at) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(at)) U;
  }
  template <class U, class... Args>
  void construct(U* at, Args&&... args) {
    ::new (static_cast<void*>(at)) U(std::forward<Args>(args)...);
  }
};

template <int Width>
struct WideBvh {
  // Nodes and packs share one array of 32-byte blocks, in depth-first
  // order, each node's leaf packs right after the node itself: a ray that
  // enters a leaf usually finds its triangles a few cache lines from the
  // node it just tested, not in a separate array (on incoherent rays the
  // walk waits on these misses more than it computes). blocks[0] is the root.
  struct alignas(32) Block {
    unsigned char bytes[32];
  };
  static constexpr std::uint32_t kNodeBlocks = sizeof(WideNode<Width>) / sizeof(Block);
  static constexpr std::uint32_t kPackBlocks = sizeof(TrianglePack) / sizeof(Block);

  // Growing the array leaves the new blocks unwritten (BlockAllocator):
  // whoever sizes it writes every byte of every block.
  std::vector<Block, BlockAllocator<Block>> blocks;  // empty for an empty mesh
  std::vector<std::uint32_t> node_blocks;  // every node's first block, in order (for statistics)
  WideLeaves leaves = WideLeaves::vertex_packs;
  // index_packs: the mesh the ids index, not owned (the accelerator keeps it
  // alive); null for vertex_packs.
  const Vec3f* positions = nullptr;
  const std::array<std::uint32_t, 3>* indices = nullptr;
  std::size_t pack_count = 0;
  std::size_t triangle_references = 0;  // used lanes over all packs
  unsigned max_depth = 0;               // of the wide tree; the root has depth 0

  bool empty() const { return blocks.empty(); }
  // The tree's box: the union of the root's child boxes (empty for an empty tree).
  Aabb bounds() const {
    Aabb box;
    if (empty()) return box;
    for (int slot = 0; slot < Width; ++slot) {
      const Aabb child = node(0).child_bounds(slot);
      if (!child.is_empty()) box.extend(child);
    }
    return box;
  }
  const WideNode<Width>& node(std::uint32_t ref) const {
    return *std::launder(reinterpret_cast<const WideNode<Width>*>(blocks.data() + ref));
  }
  // The p-th pack of the leaf whose first block is `first` (vertex_packs).
  const TrianglePack& pack(std::uint32_t first, std::uint32_t p) const {
    return *std::launder(reinterpret_cast<const TrianglePack*>(blocks.data() + first + p * kPackBlocks));
  }
  // The p-th pack of the leaf whose first pack is `first` (index_packs:
  // counted in IndexPacks, two to a block).
  const IndexPack& index_pack(std::uint32_t first, std::uint32_t p) const {
    return std::launder(reinterpret_cast<const IndexPack*>(blocks.data()))[first + p];
  }
  // The triangle ids of the p-th pack of a leaf, in either layout.
  const std::uint32_t* pack_ids(std::uint32_t first, std::uint32_t p) const {
    return leaves == WideLeaves::index_packs ? index_pack(first, p).id : pack(first, p).id;
  }

  // Triangles (used lanes) of the leaf `ref`.
  std::size_t leaf_triangles(std::uint32_t ref) const {
    std::size_t triangles = 0;
    for (std::uint32_t p = 0; p < ChildRef::pack_count(ref); ++p) {
      const std::uint32_t* ids = pack_ids(ChildRef::first_pack(ref), p);
      for (int lane = 0; lane < kPackWidth; ++lane) triangles += ids[lane] != kInvalidPrim;
    }
    return triangles;
  }

  // Single-ray queries, with the same answers as Bvh2 (closest hit, lowest
  // triangle index among equal distances). They cross into the chosen
  // kernel once per call; batches should use the Accelerator interface.
  Hit intersect(const Ray& ray, WideIsa isa, TriangleTest test = TriangleTest::watertight) const;
  bool occluded(const Ray& ray, WideIsa isa, TriangleTest test = TriangleTest::watertight) const;
};
static_assert(sizeof(TrianglePack) % 32 == 0 && sizeof(WideNode<4>) % 32 == 0 && sizeof(WideNode<8>) % 32 == 0);

// Collapses a binary BVH into the wide tree of least SAH cost (with the
// given constants; the overload without them uses 1 and 1): which BVH2
// nodes become wide nodes, which are pulled up into their ancestors' slots
// and which subtrees of up to two packs become one leaf, chosen by dynamic
// programming over the BVH2 (Ylitie, Karras and Laine 2017). Leaves become
// packs of the given layout (index_packs: the caller sets positions and
// indices). The BVH2's padded boxes are kept as they are.
template <int Width>
WideBvh<Width> collapse_to_wide(const Bvh2& binary, WideLeaves leaves = WideLeaves::vertex_packs);

// SAH cost of the wide tree with the given constants, as measure_shape does
// for a Bvh2: an inner node costs traversal_cost (one SIMD box test), a leaf
// triangle_cost per lane of its packs (a pack is one test of kPackWidth
// triangles however many it holds, as the builders' pack-costed SAH counts).
template <int Width>
double wide_sah_cost(const WideBvh<Width>& bvh, float traversal_cost, float triangle_cost);

}  // namespace rtaccel::bvh
