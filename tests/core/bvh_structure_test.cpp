// Invariants of a built BVH2, checked by walking the tree.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/median_builder.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "test_support.hpp"

namespace rtaccel::bvh {
namespace {

bool contains(const Aabb& outer, const Aabb& inner) {
  return outer.min.x <= inner.min.x && outer.min.y <= inner.min.y && outer.min.z <= inner.min.z &&
         outer.max.x >= inner.max.x && outer.max.y >= inner.max.y && outer.max.z >= inner.max.z;
}

struct TreeFacts {
  std::vector<std::uint32_t> leaf_triangle_ids;
  unsigned max_depth = 0;
  std::size_t max_leaf = 0;
  std::size_t reachable_nodes = 0;
};

// Walks from the root checking that children are adjacent and after their
// parent, that every box holds its children and its triangles' vertices.
TreeFacts walk(const Bvh2& bvh, const TriangleMesh& mesh) {
  TreeFacts facts;
  std::vector<std::pair<std::uint32_t, unsigned>> pending{{0, 0}};
  while (!pending.empty()) {
    auto [index, depth] = pending.back();
    pending.pop_back();
    ++facts.reachable_nodes;
    facts.max_depth = std::max(facts.max_depth, depth);
    const Bvh2Node& node = bvh.nodes.at(index);
    if (node.is_leaf()) {
      facts.max_leaf = std::max<std::size_t>(facts.max_leaf, node.triangle_count);
      for (std::uint32_t i = node.first_index; i < node.first_index + node.triangle_count; ++i) {
        const std::uint32_t id = bvh.triangle_ids.at(i);
        facts.leaf_triangle_ids.push_back(id);
        Aabb triangle_box;
        for (std::uint32_t vertex : mesh.indices[id]) triangle_box.extend(mesh.positions[vertex]);
        EXPECT_TRUE(contains(node.bounds(), triangle_box)) << "leaf " << index;
      }
    } else {
      EXPECT_GT(node.first_index, index);
      EXPECT_LT(node.first_index + 1, bvh.nodes.size());
      for (std::uint32_t child : {node.first_index, node.first_index + 1}) {
        EXPECT_TRUE(contains(node.bounds(), bvh.nodes[child].bounds())) << "node " << index;
        pending.push_back({child, depth + 1});
      }
    }
  }
  return facts;
}

void check_tree(const Bvh2& bvh, const TriangleMesh& mesh, std::size_t leaf_limit, unsigned depth_limit) {
  const TreeFacts facts = walk(bvh, mesh);
  EXPECT_EQ(facts.reachable_nodes, bvh.nodes.size()) << "unreachable nodes";
  EXPECT_LE(facts.max_depth, depth_limit);
  EXPECT_LE(facts.max_leaf, leaf_limit);
  // Every valid triangle exactly once.
  std::vector<std::uint32_t> ids = facts.leaf_triangle_ids;
  std::sort(ids.begin(), ids.end());
  std::vector<std::uint32_t> expected(mesh.triangle_count());
  for (std::uint32_t i = 0; i < expected.size(); ++i) expected[i] = i;
  EXPECT_EQ(ids, expected);
  const Bvh2Shape shape = measure_shape(bvh, 1, 1);
  EXPECT_EQ(shape.max_depth, facts.max_depth);
  EXPECT_EQ(shape.nodes, bvh.nodes.size());
  EXPECT_EQ(shape.leaves * 2 - 1, shape.nodes);  // a full binary tree
}

TEST(BvhStructure, ObjectMedianTreeInvariants) {
  const TriangleMesh mesh = gen::clustered_triangles(10000, 5);
  BuildOptions options;
  for (unsigned leaf_size : {1u, 4u, 9u}) {
    options.max_leaf_size = leaf_size;
    check_tree(ObjectMedianBuilder(options).build(mesh), mesh, leaf_size, 64);
  }
}

TEST(BvhStructure, BinnedSahTreeInvariants) {
  const TriangleMesh mesh = gen::clustered_triangles(10000, 5);
  BuildOptions options;
  for (unsigned bins : {2u, 16u, 32u}) {
    options.sah_bins = bins;
    check_tree(BinnedSahBuilder(options).build(mesh), mesh, options.sah_max_leaf_size, 64);
  }
}

TEST(BvhStructure, DepthLimitIsHonoured) {
  const TriangleMesh mesh = gen::uniform_triangles(4000, 2);
  BuildOptions options;
  options.max_depth = 5;
  const Bvh2 median = ObjectMedianBuilder(options).build(mesh);
  EXPECT_LE(measure_shape(median, 1, 1).max_depth, 5u);
  const Bvh2 sah = BinnedSahBuilder(options).build(mesh);
  EXPECT_LE(measure_shape(sah, 1, 1).max_depth, 5u);
}

TEST(BvhStructure, SahCostIsLowerThanMedianOnClusteredScene) {
  // Not a speed claim: the SAH builder minimizes this cost greedily, so on a
  // clustered scene it must end below a split that ignores areas.
  const TriangleMesh mesh = gen::clustered_triangles(20000, 3);
  BuildOptions options;
  options.max_leaf_size = 4;
  options.sah_max_leaf_size = 4;
  const double median_cost = measure_shape(ObjectMedianBuilder(options).build(mesh), 1, 1).sah_cost;
  const double sah_cost = measure_shape(BinnedSahBuilder(options).build(mesh), 1, 1).sah_cost;
  EXPECT_LT(sah_cost, median_cost);
}

TEST(BvhStructure, SingleRootLeafForTinyMesh) {
  TriangleMesh mesh;
  test::add_square_z(mesh, 0, 0, 1, 1, 0);
  const Bvh2 bvh = BinnedSahBuilder(BuildOptions{}).build(mesh);
  ASSERT_EQ(bvh.nodes.size(), 1u);
  EXPECT_TRUE(bvh.nodes[0].is_leaf());
  EXPECT_EQ(bvh.nodes[0].triangle_count, 2u);
}

TEST(AccelStats, CountsBytesAndConstants) {
  const TriangleMesh mesh = gen::uniform_triangles(3000, 4);
  BuildOptions options;
  options.accel = "bvh-sah";
  options.sah_traversal_cost = 2.0f;
  const auto before = std::chrono::steady_clock::now();
  auto accel = make_accelerator(mesh, options);
  const double outer_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - before).count();
  const AccelStats stats = accel->stats();
  EXPECT_EQ(stats.accel, "bvh-sah");
  EXPECT_EQ(stats.triangles, 3000u);
  EXPECT_EQ(stats.valid_triangles, 3000u);
  EXPECT_EQ(stats.bytes_per_node, 32u);
  EXPECT_EQ(stats.node_bytes, stats.nodes * 32);
  EXPECT_EQ(stats.index_bytes, 3000u * 4);
  EXPECT_EQ(stats.triangle_bytes, 3000u * sizeof(TriangleVertices));
  EXPECT_EQ(stats.total_bytes(), stats.node_bytes + stats.index_bytes + stats.triangle_bytes);
  EXPECT_FLOAT_EQ(stats.sah_traversal_cost, 2.0f);
  EXPECT_GT(stats.sah_cost, 0);
  // build_ms is timed on the same steady clock inside make_accelerator, so it
  // lies in (0, outer_ms] whatever the machine's speed: a build of 3000
  // triangles takes many ticks of a nanosecond clock. A value left unset, or
  // counted in a finer unit than milliseconds, falls outside.
  EXPECT_TRUE(std::isfinite(stats.build_ms));
  EXPECT_GT(stats.build_ms, 0.0);
  EXPECT_LE(stats.build_ms, outer_ms);
  EXPECT_LE(stats.max_leaf_triangles, options.sah_max_leaf_size);
  EXPECT_NEAR(stats.mean_leaf_triangles * double(stats.leaves), 3000.0, 1e-6);
}

}  // namespace
}  // namespace rtaccel::bvh
