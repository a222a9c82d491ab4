// bvh4 / bvh8: the collapse's invariants checked against the mesh itself,
// and both SIMD kernels (portable and, where the CPU has it, AVX2) against
// the naive reference, bit for bit. The suite-wide agreement, leak and
// degenerate-input tests cover the default kernel through accelerator_names().
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/morton_builder.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "test_support.hpp"
#include "bvh/wide_shape.hpp"

namespace rtaccel {
namespace {

using bvh::ChildRef;
using bvh::TrianglePack;
using bvh::WideBvh;
using bvh::WideNode;

Aabb child_box(const float (&bounds)[6][8], int slot) {
  return {{bounds[0][slot], bounds[1][slot], bounds[2][slot]}, {bounds[3][slot], bounds[4][slot], bounds[5][slot]}};
}
Aabb child_box(const float (&bounds)[6][4], int slot) {
  return {{bounds[0][slot], bounds[1][slot], bounds[2][slot]}, {bounds[3][slot], bounds[4][slot], bounds[5][slot]}};
}

bool contains(const Aabb& box, Vec3f point) {
  return point.x >= box.min.x && point.x <= box.max.x && point.y >= box.min.y && point.y <= box.max.y &&
         point.z >= box.min.z && point.z <= box.max.z;
}

// Walks the tree: every triangle lies inside every box above it, each node
// is reached once, and the leaves hold each valid triangle exactly once.
template <int Width>
void check_subtree(const WideBvh<Width>& wide, std::uint32_t ref, const std::vector<Aabb>& enclosing,
                   const TriangleMesh& mesh, std::vector<int>& seen_triangles, std::vector<int>& seen_nodes) {
  if (ChildRef::is_leaf(ref)) {
    ASSERT_LE(ChildRef::first_pack(ref) + ChildRef::pack_count(ref) * WideBvh<Width>::kPackBlocks, wide.blocks.size());
    for (std::uint32_t p = 0; p < ChildRef::pack_count(ref); ++p) {
      const TrianglePack& pack = wide.pack(ChildRef::first_pack(ref), p);
      for (int lane = 0; lane < bvh::kPackWidth; ++lane) {
        if (pack.id[lane] == kInvalidPrim) continue;
        ASSERT_LT(pack.id[lane], mesh.triangle_count());
        ++seen_triangles[pack.id[lane]];
        const TriangleVertices stored = pack.vertices(lane), original = mesh.vertices(pack.id[lane]);
        EXPECT_EQ(stored.v0, original.v0);
        EXPECT_EQ(stored.v1, original.v1);
        EXPECT_EQ(stored.v2, original.v2);
        for (const Aabb& box : enclosing)
          for (Vec3f vertex : {stored.v0, stored.v1, stored.v2}) ASSERT_TRUE(contains(box, vertex));
      }
    }
    return;
  }
  ASSERT_LE(ref + WideBvh<Width>::kNodeBlocks, wide.blocks.size());
  ++seen_nodes[ref];
  const WideNode<Width>& node = wide.node(ref);
  for (int slot = 0; slot < Width; ++slot) {
    const Aabb box = child_box(node.bounds, slot);
    if (box.is_empty()) continue;
    if (!ChildRef::is_leaf(node.child[slot])) {
      EXPECT_GT(node.child[slot], ref) << "depth-first order";
    } else {
      EXPECT_GT(ChildRef::first_pack(node.child[slot]), ref) << "a leaf's packs follow its node";
    }
    std::vector<Aabb> below = enclosing;
    below.push_back(box);
    check_subtree(wide, node.child[slot], below, mesh, seen_triangles, seen_nodes);
  }
}

// oversized_leaves: the BVH2 has leaves beyond one reference's 16 packs,
// which the collapse nests under extra levels.
template <int Width>
void check_invariants(const TriangleMesh& mesh, const BuildOptions& options, bool oversized_leaves = false) {
  const bvh::Bvh2 binary = bvh::BinnedSahBuilder(options).build(mesh);
  const WideBvh<Width> wide = bvh::collapse_to_wide<Width>(binary);
  const MeshValidation validation = mesh.validate();
  if (validation.valid == 0) {
    EXPECT_TRUE(wide.empty());
    return;
  }
  ASSERT_FALSE(wide.empty());
  std::vector<int> seen_triangles(mesh.triangle_count(), 0), seen_nodes(wide.blocks.size(), 0);
  check_subtree(wide, 0, {}, mesh, seen_triangles, seen_nodes);
  for (std::size_t i = 0; i < mesh.triangle_count(); ++i)
    EXPECT_EQ(seen_triangles[i], validation.flags[i] == TriangleFlag::valid ? 1 : 0) << "triangle " << i;
  // Every node reached exactly once, and nothing else is a node.
  for (std::uint32_t block : wide.node_blocks) EXPECT_EQ(seen_nodes[block], 1) << "node at block " << block;
  EXPECT_EQ(std::count(seen_nodes.begin(), seen_nodes.end(), 1), std::ptrdiff_t(wide.node_blocks.size()));
  // Blocks hold exactly the nodes and the packs.
  EXPECT_EQ(wide.blocks.size(),
            wide.node_blocks.size() * WideBvh<Width>::kNodeBlocks + wide.pack_count * WideBvh<Width>::kPackBlocks);
  EXPECT_EQ(wide.triangle_references, validation.valid);
  // Collapsing never deepens the tree, except to split oversized leaves.
  const bvh::Bvh2Shape shape = bvh::measure_shape(binary, 1.0f, 1.0f);
  if (oversized_leaves) {
    EXPECT_GT(wide.max_depth, shape.max_depth + 1);
  } else {
    EXPECT_LE(wide.max_depth, shape.max_depth + 1);
  }
}

TEST(WideBvhCollapse, InvariantsOnGeneratedScenes) {
  BuildOptions options;
  for (const TriangleMesh& mesh : {gen::uniform_triangles(3000, 1), gen::clustered_triangles(3000, 2)}) {
    check_invariants<4>(mesh, options);
    check_invariants<8>(mesh, options);
  }
}

// The statistics a build gathers while it collapses equal a walk over the
// finished tree: leaf counts exactly, the SAH cost to the bit (a saved and
// reloaded structure must report what the built one did).
template <int Width>
void check_shape_matches_walk(const TriangleMesh& mesh, const BuildOptions& options, bvh::WideLeaves leaves,
                              const std::string& what) {
  const bvh::Bvh2 binary = bvh::BinnedSahBuilder(options, bvh::kPackWidth).build(mesh);
  bvh::WideShape gathered;
  const WideBvh<Width> wide = bvh::collapse_to_wide<Width>(binary, leaves, options.sah_traversal_cost,
                                                           options.sah_triangle_cost, gathered);
  const bvh::WideShape walked = bvh::measure_wide_shape(wide, options.sah_traversal_cost, options.sah_triangle_cost);
  EXPECT_EQ(gathered.leaves, walked.leaves) << what;
  EXPECT_EQ(gathered.leaf_triangles, walked.leaf_triangles) << what;
  EXPECT_EQ(gathered.max_leaf_triangles, walked.max_leaf_triangles) << what;
  EXPECT_EQ(gathered.sah_cost, walked.sah_cost) << what;
  EXPECT_EQ(walked.sah_cost, bvh::wide_sah_cost(wide, options.sah_traversal_cost, options.sah_triangle_cost)) << what;
  EXPECT_GT(walked.leaves, 0u) << what;
}

TEST(WideBvhCollapse, GatheredShapeEqualsAWalkOverTheTree) {
  TriangleMesh one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.indices = {{0, 1, 2}};
  const std::vector<TriangleMesh> meshes = {gen::uniform_triangles(3000, 4), gen::clustered_triangles(3000, 5), one};
  for (const unsigned max_depth : {64u, 1u}) {  // 1: oversized leaves become subtrees of slices
    for (const float traversal_cost : {1.0f, 2.5f}) {
      BuildOptions options;
      options.max_depth = max_depth;
      options.sah_traversal_cost = traversal_cost;
      options.sah_triangle_cost = 0.7f;
      for (std::size_t m = 0; m < meshes.size(); ++m) {
        const std::string what = "mesh " + std::to_string(m) + " max_depth " + std::to_string(max_depth) +
                                 " traversal cost " + std::to_string(traversal_cost);
        check_shape_matches_walk<4>(meshes[m], options, bvh::WideLeaves::vertex_packs, "bvh4 " + what);
        check_shape_matches_walk<8>(meshes[m], options, bvh::WideLeaves::vertex_packs, "bvh8 " + what);
        check_shape_matches_walk<8>(meshes[m], options, bvh::WideLeaves::index_packs, "bvh8 index packs " + what);
      }
    }
  }
}

// A BVH2 that keeps its triangles' ids only (the wide builds' input)
// collapses, with the mesh for the corners, into the tree a BVH2 with its
// own corner copy gives, block for block; without the mesh it is refused
// (index packs too: the boxes of an oversized leaf's slices need corners).
TEST(WideBvhCollapse, IdsOnlyBvh2ReadsTheMeshCorners) {
  const TriangleMesh mesh = gen::clustered_triangles(70000, 9);  // above the parallel passes' threshold
  for (const unsigned threads : {1u, 2u}) {
    BuildOptions options;
    options.threads = threads;
    for (const bool morton : {false, true}) {
      const std::string what = std::string(morton ? "morton" : "sah") + " threads " + std::to_string(threads);
      const auto build = [&](bvh::LeafData data) {
        return morton ? bvh::MortonBuilder(options, 8).build(mesh, data)
                      : bvh::BinnedSahBuilder(options, bvh::kPackWidth).build(mesh, data);
      };
      const bvh::Bvh2 with_corners = build(bvh::LeafData::corners_and_ids);
      const bvh::Bvh2 ids_only = build(bvh::LeafData::ids_only);
      EXPECT_TRUE(ids_only.triangles.empty()) << what;
      EXPECT_EQ(ids_only.triangle_ids, with_corners.triangle_ids) << what;
      ASSERT_EQ(ids_only.nodes.size(), with_corners.nodes.size()) << what;
      bvh::WideShape shape_a, shape_b;
      const WideBvh<8> a = bvh::collapse_to_wide<8>(with_corners, bvh::WideLeaves::vertex_packs, 1, 1, shape_a);
      const WideBvh<8> b = bvh::collapse_to_wide<8>(ids_only, bvh::WideLeaves::vertex_packs, 1, 1, shape_b, 1, &mesh);
      ASSERT_EQ(a.blocks.size(), b.blocks.size()) << what;
      EXPECT_EQ(std::memcmp(a.blocks.data(), b.blocks.data(), a.blocks.size() * sizeof(a.blocks[0])), 0) << what;
      for (const bvh::WideLeaves leaves : {bvh::WideLeaves::vertex_packs, bvh::WideLeaves::index_packs})
        EXPECT_THROW(bvh::collapse_to_wide<8>(ids_only, leaves, 1, 1, shape_b), std::invalid_argument) << what;
    }
  }
}

// A large tree's collapse is planned on several threads: every thread
// count must give the serial collapse's tree, block for block, with the
// same statistics and SAH cost, in both leaf layouts, and with leaves too
// large for one reference (max_depth) among them.
template <int Width>
void expect_same_tree_for_every_thread_count(const bvh::Bvh2& binary, bvh::WideLeaves leaves,
                                             const std::string& what) {
  bvh::WideShape serial_shape;
  const WideBvh<Width> serial = bvh::collapse_to_wide<Width>(binary, leaves, 1, 1, serial_shape, 1);
  for (const unsigned threads : {2u, 3u, 4u}) {
    const std::string where = what + " width " + std::to_string(Width) + " threads " + std::to_string(threads);
    bvh::WideShape shape;
    const WideBvh<Width> wide = bvh::collapse_to_wide<Width>(binary, leaves, 1, 1, shape, threads);
    ASSERT_EQ(wide.blocks.size(), serial.blocks.size()) << where;
    EXPECT_EQ(std::memcmp(wide.blocks.data(), serial.blocks.data(), wide.blocks.size() * sizeof(wide.blocks[0])), 0)
        << where;
    EXPECT_EQ(wide.node_blocks, serial.node_blocks) << where;
    EXPECT_EQ(wide.pack_count, serial.pack_count) << where;
    EXPECT_EQ(wide.triangle_references, serial.triangle_references) << where;
    EXPECT_EQ(wide.max_depth, serial.max_depth) << where;
    EXPECT_EQ(shape.leaves, serial_shape.leaves) << where;
    EXPECT_EQ(shape.leaf_triangles, serial_shape.leaf_triangles) << where;
    EXPECT_EQ(shape.max_leaf_triangles, serial_shape.max_leaf_triangles) << where;
    EXPECT_EQ(shape.sah_cost, serial_shape.sah_cost) << where;
  }
  // And the serial tree is what a walk over it finds.
  const bvh::WideShape walked = bvh::measure_wide_shape(serial, 1, 1);
  EXPECT_EQ(walked.leaves, serial_shape.leaves) << what;
  EXPECT_EQ(walked.leaf_triangles, binary.triangle_ids.size()) << what;
  EXPECT_EQ(walked.sah_cost, serial_shape.sah_cost) << what;
}

TEST(WideBvhCollapse, EveryThreadCountGivesTheSerialTree) {
  const TriangleMesh mesh = gen::clustered_triangles(70000, 5);
  for (const unsigned max_depth : {64u, 7u}) {  // 7: leaves of about 550 triangles, sliced
    BuildOptions options;
    options.max_depth = max_depth;
    for (const bool morton : {false, true}) {
      const bvh::Bvh2 binary = morton ? bvh::MortonBuilder(options, 8).build(mesh)
                                      : bvh::BinnedSahBuilder(options, bvh::kPackWidth).build(mesh);
      const std::string what = std::string(morton ? "morton" : "sah") + " max_depth " + std::to_string(max_depth);
      expect_same_tree_for_every_thread_count<8>(binary, bvh::WideLeaves::vertex_packs, what + " vertex packs");
      expect_same_tree_for_every_thread_count<8>(binary, bvh::WideLeaves::index_packs, what + " index packs");
      expect_same_tree_for_every_thread_count<4>(binary, bvh::WideLeaves::vertex_packs, what + " vertex packs");
    }
  }
}

TEST(WideBvhCollapse, OversizedLeavesBecomeSubtrees) {
  // max_depth 1: the BVH2 has leaves of about 1,500 triangles, beyond one
  // leaf reference's 16 packs, so the collapse nests nodes over slices.
  BuildOptions options;
  options.max_depth = 1;
  const TriangleMesh mesh = gen::uniform_triangles(3000, 3);
  check_invariants<4>(mesh, options, true);
  check_invariants<8>(mesh, options, true);
  // And they trace like naive.
  for (const char* name : {"bvh4", "bvh8"}) {
    options.accel = name;
    const auto structure = make_accelerator(mesh, options);
    const auto reference = naive::TriangleList::build(mesh);
    for (int i = 0; i < 200; ++i) {
      const float x = float(i % 20) / 20.0f + 0.01f, y = float(i / 20) / 10.0f + 0.02f;
      const Ray ray = test::make_ray({x, y, -1.0f}, {0.01f, 0.02f, 1.0f});
      const Hit want = reference.intersect<WatertightTest>(ray);
      const Hit got = test::trace_closest(*structure, {ray})[0];
      EXPECT_EQ(got.prim, want.prim) << name << " ray " << i;
      EXPECT_EQ(got.t, want.t) << name << " ray " << i;
    }
  }
}

TEST(WideBvhCollapse, TinyAndEmptyMeshes) {
  BuildOptions options;
  check_invariants<8>(TriangleMesh{}, options);
  TriangleMesh one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.indices = {{0, 1, 2}};
  check_invariants<8>(one, options);
  check_invariants<4>(test::make_cube(-1, 1), options);
}

bool isa_available(const std::string& isa) {
  if (isa == "avx2") return bvh::cpu_has_avx2();
  if (isa == "avx512") return bvh::cpu_has_avx512();
  return true;
}

struct KernelCase {
  std::string accel;
  std::string isa;
  TriangleTest test;
};

std::string kernel_case_name(const KernelCase& c) {
  std::string name = c.accel + "_" + c.isa + (c.test == TriangleTest::watertight ? "" : "_moller_trumbore");
  return name;
}

std::vector<KernelCase> kernel_cases() {
  std::vector<KernelCase> cases;
  for (const char* accel : {"bvh4", "bvh8"})
    for (const char* isa : {"portable", "avx2", "avx512"})
      for (TriangleTest test : {TriangleTest::watertight, TriangleTest::moller_trumbore})
        cases.push_back({accel, isa, test});
  return cases;
}

class WideKernel : public ::testing::TestWithParam<KernelCase> {};

// Each kernel answers exactly as naive does: the same triangle, distance
// and barycentrics (closest), the same occlusion (any), on every ray kind.
TEST_P(WideKernel, AgreesWithNaiveBitForBit) {
  const KernelCase kernel = GetParam();
  if (!isa_available(kernel.isa)) GTEST_SKIP() << "no " << kernel.isa << " on this CPU or build";
  for (const TriangleMesh& mesh : {gen::clustered_triangles(3000, 5), gen::uniform_triangles(3000, 6)}) {
    BuildOptions options;
    options.accel = kernel.accel;
    options.wide_isa = kernel.isa;
    options.triangle_test = kernel.test;
    options.threads = 1;
    const auto accel = make_accelerator(mesh, options);
    EXPECT_EQ(accel->stats().simd, kernel.isa);
    const auto reference = naive::TriangleList::build(mesh);
    const auto generator = test::build(mesh, "bvh-sah");
    gen::RayOptions ray_options;
    ray_options.width = 40;
    ray_options.height = 40;
    for (gen::RayKind kind : {gen::RayKind::primary, gen::RayKind::diffuse, gen::RayKind::shadow, gen::RayKind::random}) {
      const std::vector<Ray> rays = gen::generate_rays(kind, mesh, *generator, ray_options);
      const std::vector<Hit> hits = test::trace_closest(*accel, rays);
      const std::vector<std::uint8_t> occluded = test::trace_any(*accel, rays);
      std::size_t mismatches = 0, reference_hits = 0;
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const Hit want = kernel.test == TriangleTest::watertight ? reference.intersect<WatertightTest>(rays[i])
                                                                 : reference.intersect<MollerTrumboreTest>(rays[i]);
        reference_hits += want.is_hit();
        const bool same = want.prim == hits[i].prim && want.t == hits[i].t && want.u == hits[i].u && want.v == hits[i].v;
        if (!same && ++mismatches <= 5)
          ADD_FAILURE() << gen::to_string(kind) << " ray " << i << ": prim " << hits[i].prim << " t " << hits[i].t
                        << " vs naive prim " << want.prim << " t " << want.t;
        EXPECT_EQ(occluded[i] == 1, want.is_hit()) << gen::to_string(kind) << " ray " << i;
      }
      if (kind != gen::RayKind::shadow) {
        EXPECT_GT(reference_hits, rays.size() / 100) << gen::to_string(kind);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryKernel, WideKernel, ::testing::ValuesIn(kernel_cases()),
                         [](const auto& test_info) { return kernel_case_name(test_info.param); });

// The double-path lanes: a ray exactly along the shared edge of two
// triangles (edge function exactly zero) must hit one of them, and the same
// one naive picks, in every kernel.
TEST(WideKernelEdges, RayAlongASharedEdgeHitsLikeNaive) {
  TriangleMesh mesh;
  test::add_square_z(mesh, 0, 0, 1, 1, 0);  // two triangles sharing the diagonal (0,0)-(1,1)
  const auto reference = naive::TriangleList::build(mesh);
  const Ray ray = test::make_ray({0.25f, 0.25f, 1.0f}, {0, 0, -1});
  const Hit want = reference.intersect<WatertightTest>(ray);
  ASSERT_TRUE(want.is_hit());
  for (const char* accel : {"bvh4", "bvh8"}) {
    for (const char* isa : {"portable", "avx2", "avx512"}) {
      if (!isa_available(isa)) continue;
      BuildOptions options;
      options.accel = accel;
      options.wide_isa = isa;
      const auto structure = make_accelerator(mesh, options);
      const std::vector<Hit> hits = test::trace_closest(*structure, {ray});
      EXPECT_EQ(hits[0].prim, want.prim) << accel << " " << isa;
      EXPECT_EQ(hits[0].t, want.t) << accel << " " << isa;
    }
  }
}

TEST(WideKernelOptions, UnknownIsaIsRejected) {
  BuildOptions options;
  options.accel = "bvh8";
  options.wide_isa = "avx9";
  EXPECT_THROW(make_accelerator(test::make_cube(0, 1), options), InvalidOptions);
}

TEST(WideKernelOptions, StatsDescribeTheLayout) {
  const TriangleMesh mesh = gen::uniform_triangles(2000, 9);
  for (const auto& [name, node_bytes] : {std::pair<const char*, std::size_t>{"bvh4", 128}, {"bvh8", 224}}) {
    const AccelStats stats = test::build(mesh, name)->stats();
    EXPECT_EQ(stats.bytes_per_node, node_bytes) << name;
    EXPECT_EQ(stats.node_bytes, (stats.nodes - stats.leaves) * node_bytes) << name;  // nodes counts leaves too
    EXPECT_EQ(stats.valid_triangles, 2000u) << name;
    // 144 bytes of vertices and 16 of ids per pack of four; 4 bytes per node in the node list.
    const std::size_t inner = stats.nodes - stats.leaves;
    EXPECT_EQ(stats.triangle_bytes / 144 * 16 + inner * 4, stats.index_bytes) << name;
    EXPECT_GE(stats.triangle_bytes / 144 * 4, 2000u) << name;
    EXPECT_GT(stats.sah_cost, 0.0) << name;
    EXPECT_FALSE(stats.simd.empty()) << name;
  }
}

}  // namespace
}  // namespace rtaccel
