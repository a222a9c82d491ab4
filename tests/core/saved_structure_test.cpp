// Saved structures (.rtaccel): a loaded tree answers every ray as the built
// one and as naive, bit for bit; every fault a file can have is an
// InvalidStructure, never a crash, a hang or a wrong answer.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "bvh/wide_serialize.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "rtaccel/saved_structure.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

using bvh::ChildRef;
using bvh::WideBvh;
using bvh::WideNode;

std::vector<Ray> rays_for(const TriangleMesh& mesh) {
  const auto generator = test::build(mesh, "bvh-sah");
  gen::RayOptions options;
  options.width = 48;
  options.height = 40;
  std::vector<Ray> rays = gen::generate_rays(gen::RayKind::primary, mesh, *generator, options);
  const std::vector<Ray> diffuse = gen::generate_rays(gen::RayKind::diffuse, mesh, *generator, options);
  rays.insert(rays.end(), diffuse.begin(), diffuse.end());
  return rays;
}

void expect_same_hits(const std::vector<Hit>& got, const std::vector<Hit>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const bool same = got[i].prim == want[i].prim && got[i].t == want[i].t && got[i].u == want[i].u &&
                      got[i].v == want[i].v;
    if (!same && ++mismatches <= 3)
      ADD_FAILURE() << what << " ray " << i << ": prim " << got[i].prim << " vs " << want[i].prim;
  }
  EXPECT_EQ(mismatches, 0u) << what;
}

// The file with its checksum made right again after an edit, so that the
// loader's later checks are the ones that must catch the edit.
std::vector<std::byte> with_checksum(std::vector<std::byte> bytes) {
  const std::uint64_t sum = bvh::structure_checksum(std::span(bytes).first(bytes.size() - 8));
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  return bytes;
}

void expect_rejected(const std::vector<std::byte>& bytes, const std::string& message_part) {
  try {
    load_structure(bytes, BuildOptions{});
    ADD_FAILURE() << "loaded; expected an error containing '" << message_part << "'";
  } catch (const InvalidStructure& error) {
    EXPECT_NE(std::string(error.what()).find(message_part), std::string::npos) << error.what();
  }
}

TEST(SavedStructure, LoadedTreesAnswerAsBuiltOnesAndNaive) {
  TriangleMesh one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.indices = {{0, 1, 2}};
  const std::vector<TriangleMesh> meshes = {gen::displaced_sphere(12), gen::clustered_triangles(3000, 5), one,
                                            TriangleMesh{}};
  for (const char* accel : {"bvh4", "bvh8"}) {
    for (std::size_t m = 0; m < meshes.size(); ++m) {
      const TriangleMesh& mesh = meshes[m];
      const std::string what = std::string(accel) + " mesh " + std::to_string(m);
      BuildOptions options;
      options.accel = accel;
      const auto built = make_accelerator(mesh, options);
      const std::vector<std::byte> bytes = save_structure(*built);
      const auto loaded = load_structure(bytes, options);
      const AccelStats a = built->stats(), b = loaded->stats();
      EXPECT_EQ(b.accel, a.accel) << what;
      EXPECT_EQ(b.triangles, a.triangles) << what;
      EXPECT_EQ(b.valid_triangles, a.valid_triangles) << what;
      EXPECT_EQ(b.nodes, a.nodes) << what;
      EXPECT_EQ(b.leaves, a.leaves) << what;
      EXPECT_EQ(b.max_depth, a.max_depth) << what;
      EXPECT_EQ(b.total_bytes(), a.total_bytes()) << what;
      EXPECT_EQ(b.sah_cost, a.sah_cost) << what;
      // Saving the loaded structure gives the same bytes.
      EXPECT_EQ(save_structure(*loaded), bytes) << what;
      if (mesh.triangle_count() == 0) continue;
      const std::vector<Ray> rays = rays_for(mesh);
      const auto reference = naive::TriangleList::build(mesh);
      std::vector<Hit> want(rays.size());
      for (std::size_t i = 0; i < rays.size(); ++i) want[i] = reference.intersect<WatertightTest>(rays[i]);
      expect_same_hits(test::trace_closest(*loaded, rays), want, what);
      const std::vector<std::uint8_t> occluded = test::trace_any(*loaded, rays);
      for (std::size_t i = 0; i < rays.size(); ++i) ASSERT_EQ(occluded[i], want[i].is_hit() ? 1 : 0) << what << i;
    }
  }
}

// A loaded structure refits to the mesh it was built from, moved.
TEST(SavedStructure, LoadedTreesRefit) {
  TriangleMesh mesh = gen::displaced_sphere(10);
  const auto loaded = load_structure(save_structure(*make_accelerator(mesh, BuildOptions{})), BuildOptions{});
  for (Vec3f& p : mesh.positions) p = p * 1.5f + Vec3f(0.25f, 0.0f, 0.0f);
  ASSERT_TRUE(loaded->refit(mesh));
  const std::vector<Ray> rays = rays_for(mesh);
  const auto reference = naive::TriangleList::build(mesh);
  std::vector<Hit> want(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) want[i] = reference.intersect<WatertightTest>(rays[i]);
  expect_same_hits(test::trace_closest(*loaded, rays), want, "refitted");
  // A mesh with other triangles is refused, and the structure stays usable.
  TriangleMesh other = gen::displaced_sphere(6);
  EXPECT_FALSE(loaded->refit(other));
  expect_same_hits(test::trace_closest(*loaded, rays), want, "after a refused refit");
}

// The file depends on the tree only: the same build on one thread and on
// two (the same tree) saves to the same bytes, node padding included. The
// mesh is large enough for the parallel passes (primitive set-up, bounds)
// and has invalid triangles among the valid ones.
TEST(SavedStructure, TheSameTreeSavesToTheSameBytes) {
  TriangleMesh mesh = gen::clustered_triangles(90000, 8);
  for (std::size_t i = 5; i < mesh.indices.size(); i += 7) mesh.indices[i][2] = mesh.indices[i][0];  // degenerate
  for (std::size_t i = 3; i < mesh.indices.size(); i += 1001) mesh.indices[i][1] = 0xFFFFFFF0u;  // out of range
  for (const char* accel : {"bvh4", "bvh8"}) {
    for (const char* builder : {"sah", "morton"}) {
      BuildOptions options;
      options.accel = accel;
      options.wide_builder = builder;
      options.threads = 1;
      const auto serial = make_accelerator(mesh, options);
      EXPECT_EQ(serial->stats().valid_triangles, mesh.validate().valid) << accel << " " << builder;
      const std::vector<std::byte> one = save_structure(*serial);
      options.threads = 2;
      EXPECT_EQ(save_structure(*make_accelerator(mesh, options)), one) << accel << " " << builder;
    }
  }
}

TEST(SavedStructure, OnlyWideTreesCanBeSaved) {
  BuildOptions options;
  options.accel = "bvh-sah";
  EXPECT_THROW(save_structure(*make_accelerator(test::make_cube(0, 1), options)), InvalidOptions);
}

class SavedStructureFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    BuildOptions options;
    mesh_ = gen::clustered_triangles(2000, 3);
    bytes_ = save_structure(*make_accelerator(mesh_, options));
  }
  std::uint32_t u32(std::size_t at) const {
    std::uint32_t v;
    std::memcpy(&v, bytes_.data() + at, 4);
    return v;
  }
  void set_u32(std::vector<std::byte>& bytes, std::size_t at, std::uint32_t v) const {
    std::memcpy(bytes.data() + at, &v, 4);
  }
  void set_u64(std::vector<std::byte>& bytes, std::size_t at, std::uint64_t v) const {
    std::memcpy(bytes.data() + at, &v, 8);
  }
  // Offset in the file of the child reference in `slot` of the root node.
  static std::size_t root_child(int slot) { return 64 + offsetof(WideNode<8>, child) + 4 * std::size_t(slot); }

  TriangleMesh mesh_;
  std::vector<std::byte> bytes_;
};

TEST_F(SavedStructureFaults, EveryTruncationIsAnError) {
  for (std::size_t size = 0; size < bytes_.size(); size += (size < 200 ? 1 : 997)) {
    const std::vector<std::byte> prefix(bytes_.begin(), bytes_.begin() + std::ptrdiff_t(size));
    EXPECT_THROW(load_structure(prefix, BuildOptions{}), InvalidStructure) << size;
  }
  std::vector<std::byte> longer = bytes_;
  longer.push_back(std::byte{0});
  expect_rejected(longer, "trailing bytes");
}

TEST_F(SavedStructureFaults, HeaderFaults) {
  std::vector<std::byte> bytes = bytes_;
  bytes[0] = std::byte{'X'};
  expect_rejected(bytes, "no RTAS magic");
  bytes = bytes_;
  set_u32(bytes, 4, 2);
  expect_rejected(bytes, "version 2");
  bytes = bytes_;
  set_u32(bytes, 8, 16);
  expect_rejected(with_checksum(bytes), "node width 16");
  bytes = bytes_;
  set_u32(bytes, 12, 96);
  expect_rejected(with_checksum(bytes), "another node layout");
  // Absurd counts: no allocation of what they claim.
  bytes = bytes_;
  set_u64(bytes, 40, std::uint64_t(1) << 60);
  expect_rejected(with_checksum(bytes), "truncated");
  bytes = bytes_;
  set_u64(bytes, 48, ~std::uint64_t(0));
  expect_rejected(with_checksum(bytes), "truncated");
}

TEST_F(SavedStructureFaults, ChangedBytesFailTheChecksum) {
  for (std::size_t at : {std::size_t(64), bytes_.size() / 2, bytes_.size() - 9}) {
    std::vector<std::byte> bytes = bytes_;
    bytes[at] ^= std::byte{0x10};
    expect_rejected(bytes, "checksum");
  }
}

TEST_F(SavedStructureFaults, TreesTheKernelsCouldNotTraceSafely) {
  ASSERT_FALSE(ChildRef::is_leaf(u32(root_child(0))) && ChildRef::is_leaf(u32(root_child(1))));
  int inner = ChildRef::is_leaf(u32(root_child(0))) ? 1 : 0;
  std::vector<std::byte> bytes = bytes_;
  set_u32(bytes, root_child(inner), 0);  // a cycle back to the root
  expect_rejected(with_checksum(bytes), "not a node after its parent");
  bytes = bytes_;
  set_u32(bytes, root_child(inner), 1);  // inside the root node, not a node start
  expect_rejected(with_checksum(bytes), "not a node after its parent");
  bytes = bytes_;
  set_u32(bytes, root_child(inner), 0x7fffffff);  // past the blocks
  expect_rejected(with_checksum(bytes), "not a node after its parent");
  // Two slots sharing one child: a graph, not a tree.
  int other = -1;
  for (int slot = 0; slot < 8 && other < 0; ++slot)
    if (slot != inner && !ChildRef::is_leaf(u32(root_child(slot))) && u32(root_child(slot)) != 0) other = slot;
  ASSERT_GE(other, 0);
  bytes = bytes_;
  set_u32(bytes, root_child(other), u32(root_child(inner)));
  expect_rejected(with_checksum(bytes), "two parents");
  // A leaf whose packs run past the blocks.
  bytes = bytes_;
  set_u32(bytes, root_child(inner), ChildRef::leaf(ChildRef::kMaxFirstPack, 16));
  expect_rejected(with_checksum(bytes), "leaf packs outside");
}

TEST_F(SavedStructureFaults, TriangleIdsBeyondTheMesh) {
  // The header's mesh triangle count lowered below the ids the packs hold.
  std::vector<std::byte> bytes = bytes_;
  set_u64(bytes, 24, 10);
  expect_rejected(with_checksum(bytes), "but the mesh has 10 triangles");
}

// A chain of nodes deeper than the kernels' stacks, built by hand.
TEST(SavedStructure, TooDeepATreeIsRejected) {
  WideBvh<8> chain;
  const int depth = bvh::kWideStackLevels + 4;
  chain.blocks.resize(std::size_t(depth) * WideBvh<8>::kNodeBlocks + WideBvh<8>::kPackBlocks);
  for (int level = 0; level < depth; ++level) {
    WideNode<8> node{};
    for (int slot = 0; slot < 8; ++slot)
      for (int axis = 0; axis < 3; ++axis) {
        node.bounds[axis][slot] = slot == 0 ? 0.0f : std::numeric_limits<float>::infinity();
        node.bounds[axis + 3][slot] = slot == 0 ? 1.0f : -std::numeric_limits<float>::infinity();
      }
    const std::uint32_t ref = std::uint32_t(level) * WideBvh<8>::kNodeBlocks;
    node.child[0] = level + 1 < depth ? ref + WideBvh<8>::kNodeBlocks : ChildRef::leaf(ref + WideBvh<8>::kNodeBlocks, 1);
    std::memcpy(chain.blocks.data() + ref, &node, sizeof node);
    chain.node_blocks.push_back(ref);
  }
  bvh::TrianglePack pack{};
  for (int lane = 0; lane < bvh::kPackWidth; ++lane) pack.id[lane] = kInvalidPrim;
  std::memcpy(chain.blocks.data() + std::size_t(depth) * WideBvh<8>::kNodeBlocks, &pack, sizeof pack);
  chain.pack_count = 1;
  chain.max_depth = unsigned(depth);
  expect_rejected(bvh::save_wide(chain, 1), "levels the kernels trace");
}

}  // namespace
}  // namespace rtaccel
