// The .rtaccel format, version 1 (docs/file-formats.md), all little-endian:
//
//   0  "RTAS", uint32 version = 1, uint32 node width (4 or 8),
//   12 uint32 node bytes, uint32 pack bytes (this build's layout: a file of
//      another layout is refused, not reinterpreted), uint32 max depth,
//   24 uint64 mesh triangles, uint64 triangle references, uint64 blocks,
//      uint64 nodes, uint64 packs,
//   64 the blocks (32 bytes each, WideBvh::blocks), the nodes' first blocks
//      (uint32 each), then a uint64 checksum of everything before it.
//
// The blocks are stored as the kernels read them, so a load is one copy.
// The loader trusts nothing: sizes before allocation, the checksum, then
// the tree itself, walked from the root.
#include "wide_serialize.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <string>

#include "rtaccel/saved_structure.hpp"

namespace rtaccel::bvh {

namespace {

constexpr char kMagic[4] = {'R', 'T', 'A', 'S'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 64;
constexpr std::size_t kChecksumBytes = 8;
constexpr std::size_t kBlockBytes = 32;

static_assert(std::endian::native == std::endian::little,
              "the .rtaccel format stores blocks as a little-endian machine holds them");

std::uint32_t load_u32(const std::byte* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::uint64_t load_u64(const std::byte* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
void store_u32(std::byte* p, std::uint32_t v) { std::memcpy(p, &v, 4); }
void store_u64(std::byte* p, std::uint64_t v) { std::memcpy(p, &v, 8); }

// FNV-1a over 64-bit little-endian words, the tail zero-padded: not a
// cryptographic hash, a check that the bytes are those that were saved.
std::uint64_t checksum(std::span<const std::byte> bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) hash = (hash ^ load_u64(bytes.data() + i)) * 0x100000001b3ull;
  if (i < bytes.size()) {
    std::byte tail[8] = {};
    std::memcpy(tail, bytes.data() + i, bytes.size() - i);
    hash = (hash ^ load_u64(tail)) * 0x100000001b3ull;
  }
  return hash ^ (hash >> 29);
}

[[noreturn]] void fail(const std::string& problem) { throw InvalidStructure(problem); }

struct Header {
  std::uint32_t width, node_bytes, pack_bytes, max_depth;
  std::uint64_t mesh_triangles, triangle_references, blocks, nodes, packs;
};

Header read_header(std::span<const std::byte> bytes) {
  if (bytes.size() < 8)
    fail("not a .rtaccel structure file: " + std::to_string(bytes.size()) + " bytes, too short for its header");
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) fail("not a .rtaccel structure file (no RTAS magic)");
  const std::uint32_t version = load_u32(bytes.data() + 4);
  if (version != kVersion)
    fail(".rtaccel version " + std::to_string(version) + "; this build reads version " + std::to_string(kVersion));
  if (bytes.size() < kHeaderBytes + kChecksumBytes)
    fail("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the header");
  const std::byte* p = bytes.data();
  Header h{load_u32(p + 8),  load_u32(p + 12), load_u32(p + 16), load_u32(p + 20), load_u64(p + 24),
           load_u64(p + 32), load_u64(p + 40), load_u64(p + 48), load_u64(p + 56)};
  if (h.width != 4 && h.width != 8) fail("node width " + std::to_string(h.width) + " (4 or 8 expected)");
  return h;
}

}  // namespace

int saved_wide_width(std::span<const std::byte> bytes) { return int(read_header(bytes).width); }

std::uint64_t structure_checksum(std::span<const std::byte> bytes_before_checksum) {
  return checksum(bytes_before_checksum);
}

template <int Width>
std::vector<std::byte> save_wide(const WideBvh<Width>& bvh, std::size_t mesh_triangles) {
  const std::size_t body = bvh.blocks.size() * kBlockBytes + bvh.node_blocks.size() * 4;
  std::vector<std::byte> bytes(kHeaderBytes + body + kChecksumBytes);
  std::byte* p = bytes.data();
  std::memcpy(p, kMagic, 4);
  store_u32(p + 4, kVersion);
  store_u32(p + 8, Width);
  store_u32(p + 12, sizeof(WideNode<Width>));
  store_u32(p + 16, sizeof(TrianglePack));
  store_u32(p + 20, bvh.max_depth);
  store_u64(p + 24, mesh_triangles);
  store_u64(p + 32, bvh.triangle_references);
  store_u64(p + 40, bvh.blocks.size());
  store_u64(p + 48, bvh.node_blocks.size());
  store_u64(p + 56, bvh.pack_count);
  std::byte* out = p + kHeaderBytes;
  if (!bvh.blocks.empty()) std::memcpy(out, bvh.blocks.data(), bvh.blocks.size() * kBlockBytes);
  out += bvh.blocks.size() * kBlockBytes;
  if (!bvh.node_blocks.empty()) std::memcpy(out, bvh.node_blocks.data(), bvh.node_blocks.size() * 4);
  store_u64(bytes.data() + bytes.size() - kChecksumBytes,
            checksum(std::span(bytes).first(bytes.size() - kChecksumBytes)));
  return bytes;
}

namespace {

// The canonical unused slot: an empty box (every ray misses it) and child 0.
template <int Width>
bool is_unused_slot(const WideNode<Width>& node, int slot) {
  for (int axis = 0; axis < 3; ++axis)
    if (!(node.bounds[axis][slot] == std::numeric_limits<float>::infinity() &&
          node.bounds[axis + 3][slot] == -std::numeric_limits<float>::infinity()))
      return false;
  return node.child[slot] == 0;
}

// Walks the loaded tree from the root: every child a ray can enter is a
// node start after its parent (so the walk cannot cycle), reached from one
// parent only (a tree, not a graph whose paths multiply), no deeper than
// the kernels' stacks, or a leaf whose packs lie inside the blocks and
// whose triangle ids name the mesh's triangles. Returns the counts found.
template <int Width>
void check_tree(const WideBvh<Width>& bvh, const Header& header) {
  constexpr std::uint32_t kNodeBlocks = WideBvh<Width>::kNodeBlocks, kPackBlocks = WideBvh<Width>::kPackBlocks;
  const std::uint64_t blocks = bvh.blocks.size();
  // 0: not a node start; 1: a node not yet reached; 2: reached.
  std::vector<std::uint8_t> node_state(blocks, 0);
  for (std::size_t i = 0; i < bvh.node_blocks.size(); ++i) {
    const std::uint64_t start = bvh.node_blocks[i];
    if (start + kNodeBlocks > blocks) fail("node " + std::to_string(i) + " lies past the blocks");
    if (i > 0 && start < std::uint64_t(bvh.node_blocks[i - 1]) + kNodeBlocks)
      fail("node " + std::to_string(i) + " overlaps the node before it (nodes must be in ascending order)");
    node_state[start] = 1;
  }
  if (bvh.node_blocks.empty() || bvh.node_blocks[0] != 0) fail("the root (block 0) is not a node");
  struct Pending {
    std::uint32_t ref;
    unsigned depth;
  };
  std::vector<Pending> pending{{0, 0}};
  node_state[0] = 2;
  std::uint64_t references = 0, packs = 0, nodes = 1;
  unsigned max_depth = 0;
  while (!pending.empty()) {
    const Pending at = pending.back();
    pending.pop_back();
    max_depth = std::max(max_depth, at.depth);
    const WideNode<Width>& node = bvh.node(at.ref);
    for (int slot = 0; slot < Width; ++slot) {
      if (is_unused_slot(node, slot)) continue;
      const std::uint32_t ref = node.child[slot];
      const std::string where = "node at block " + std::to_string(at.ref) + ", slot " + std::to_string(slot);
      if (ChildRef::is_leaf(ref)) {
        const std::uint64_t first = ChildRef::first_pack(ref), count = ChildRef::pack_count(ref);
        if (first <= at.ref || first + count * kPackBlocks > blocks)
          fail(where + ": leaf packs outside the blocks after the node");
        for (std::uint32_t p = 0; p < count; ++p) {
          for (const std::uint32_t id : bvh.pack(std::uint32_t(first), p).id) {
            if (id == kInvalidPrim) continue;
            if (id >= header.mesh_triangles)
              fail(where + ": triangle id " + std::to_string(id) + " but the mesh has " +
                   std::to_string(header.mesh_triangles) + " triangles");
            ++references;
          }
        }
        packs += count;
        max_depth = std::max(max_depth, at.depth + 1);
        continue;
      }
      if (ref <= at.ref || ref >= blocks || node_state[ref] == 0)
        fail(where + ": child " + std::to_string(ref) + " is not a node after its parent");
      if (node_state[ref] == 2) fail(where + ": node " + std::to_string(ref) + " has two parents");
      if (at.depth + 1 >= unsigned(kWideStackLevels) - 1)
        fail(where + ": deeper than the " + std::to_string(kWideStackLevels - 1) + " levels the kernels trace");
      node_state[ref] = 2;
      ++nodes;
      pending.push_back({ref, at.depth + 1});
    }
  }
  if (nodes != header.nodes)
    fail(std::to_string(header.nodes - nodes) + " of the " + std::to_string(header.nodes) +
         " nodes are not reached from the root");
  if (references != header.triangle_references || packs != header.packs)
    fail("the header's counts (" + std::to_string(header.triangle_references) + " triangle references, " +
         std::to_string(header.packs) + " packs) differ from the tree's (" + std::to_string(references) + ", " +
         std::to_string(packs) + ")");
  if (max_depth != header.max_depth)
    fail("the header's depth " + std::to_string(header.max_depth) + " differs from the tree's " +
         std::to_string(max_depth));
}

}  // namespace

template <int Width>
WideBvh<Width> load_wide(std::span<const std::byte> bytes, LoadedWide& facts) {
  const Header header = read_header(bytes);
  if (header.width != Width) fail("a bvh" + std::to_string(header.width) + " structure, not bvh" + std::to_string(Width));
  if (header.node_bytes != sizeof(WideNode<Width>) || header.pack_bytes != sizeof(TrianglePack))
    fail("made by a build with another node layout (" + std::to_string(header.node_bytes) + "-byte nodes, " +
         std::to_string(header.pack_bytes) + "-byte packs; this build has " + std::to_string(sizeof(WideNode<Width>)) +
         " and " + std::to_string(sizeof(TrianglePack)) + ")");
  // Sizes before any allocation: each count is bounded by the bytes there are.
  const std::uint64_t available = bytes.size() - kHeaderBytes - kChecksumBytes;
  const std::string claimed = "the header says " + std::to_string(header.blocks) + " blocks and " +
                              std::to_string(header.nodes) + " nodes";
  if (header.blocks > available / kBlockBytes || header.nodes > available / 4 ||
      header.blocks * kBlockBytes + header.nodes * 4 > available)
    fail("truncated: " + claimed + ", more than the file's " + std::to_string(bytes.size()) + " bytes hold");
  if (header.blocks * kBlockBytes + header.nodes * 4 < available)
    fail("trailing bytes: " + claimed + ", which make " +
         std::to_string(kHeaderBytes + header.blocks * kBlockBytes + header.nodes * 4 + kChecksumBytes) +
         " bytes, but the file has " + std::to_string(bytes.size()));
  if (header.blocks > ChildRef::kLeafBit) fail("more blocks than a child reference can address");
  const std::uint64_t stored = load_u64(bytes.data() + bytes.size() - kChecksumBytes);
  if (stored != checksum(bytes.first(bytes.size() - kChecksumBytes)))
    fail("checksum mismatch: the file is corrupt or was changed after it was saved");
  WideBvh<Width> bvh;
  bvh.blocks.resize(header.blocks);
  bvh.node_blocks.resize(header.nodes);
  const std::byte* in = bytes.data() + kHeaderBytes;
  if (header.blocks != 0) std::memcpy(bvh.blocks.data(), in, header.blocks * kBlockBytes);
  in += header.blocks * kBlockBytes;
  if (header.nodes != 0) std::memcpy(bvh.node_blocks.data(), in, header.nodes * 4);
  bvh.pack_count = header.packs;
  bvh.triangle_references = header.triangle_references;
  bvh.max_depth = header.max_depth;
  if (header.blocks == 0) {
    if (header.nodes != 0 || header.packs != 0 || header.triangle_references != 0 || header.max_depth != 0)
      fail("an empty tree with nodes, packs or references");
  } else {
    check_tree(bvh, header);
  }
  facts.mesh_triangles = header.mesh_triangles;
  return bvh;
}

template std::vector<std::byte> save_wide<4>(const WideBvh<4>&, std::size_t);
template std::vector<std::byte> save_wide<8>(const WideBvh<8>&, std::size_t);
template WideBvh<4> load_wide<4>(std::span<const std::byte>, LoadedWide&);
template WideBvh<8> load_wide<8>(std::span<const std::byte>, LoadedWide&);

}  // namespace rtaccel::bvh
