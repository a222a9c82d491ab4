// The parallel top-down builders (bvh-median, bvh-sah, bvh-sweep): the same
// tree for every thread count, the depth-first layout the traversal and
// stats rely on, and the full sweep's split checked against a brute-force
// search. Agreement with naive on rays is agreement_test's, for every name.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/median_builder.hpp"
#include "rtaccel/bvh/sweep_sah_builder.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "test_support.hpp"

namespace rtaccel::bvh {
namespace {

enum class Kind { median, binned, sweep };

const char* to_string(Kind kind) { return kind == Kind::median ? "median" : kind == Kind::binned ? "binned" : "sweep"; }

Bvh2 build_tree(Kind kind, const TriangleMesh& mesh, unsigned threads, BuildOptions options = {}) {
  options.threads = threads;
  switch (kind) {
    case Kind::median: return ObjectMedianBuilder(options).build(mesh);
    case Kind::binned: return BinnedSahBuilder(options).build(mesh);
    case Kind::sweep: break;
  }
  return SweepSahBuilder(options).build(mesh);
}

// More triangles than the builders' parallel thresholds (tasks from 4096
// primitives, chunked passes from 16384), clustered so that splits are
// uneven, plus a pile of one triangle repeated (the coincident-centroid
// halving, with its bounds scan) and a few unhittable triangles, some among
// the first ones (the parallel set-up closes the gaps they leave).
TriangleMesh parallel_scene() {
  TriangleMesh mesh = gen::clustered_triangles(80000, 21);
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), {{0.3f, 0.3f, 0.3f}, {0.31f, 0.3f, 0.3f}, {0.3f, 0.32f, 0.3f}});
  for (const std::ptrdiff_t at : {70000, 41000, 20000, 5000, 5000, 3})
    mesh.indices.insert(mesh.indices.begin() + at, {base, base + 1, base + 1});  // zero area
  for (int i = 0; i < 6000; ++i) mesh.indices.push_back({base, base + 1, base + 2});
  for (int i = 0; i < 10; ++i) mesh.indices.push_back({base, base, base + 1});  // zero area
  return mesh;
}

void expect_identical(const Bvh2& expected, const Bvh2& actual, const std::string& label) {
  ASSERT_EQ(expected.nodes.size(), actual.nodes.size()) << label;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < expected.nodes.size(); ++i) {
    const Bvh2Node& a = expected.nodes[i];
    const Bvh2Node& b = actual.nodes[i];
    const bool same = a.bounds_min == b.bounds_min && a.bounds_max == b.bounds_max &&
                      a.first_index == b.first_index && a.triangle_count == b.triangle_count;
    if (!same && differing++ < 3) ADD_FAILURE() << label << ": node " << i << " differs";
  }
  EXPECT_EQ(differing, 0u) << label;
  EXPECT_EQ(expected.triangle_ids, actual.triangle_ids) << label;
  ASSERT_EQ(expected.triangles.size(), actual.triangles.size()) << label;
  for (std::size_t i = 0; i < expected.triangles.size(); ++i)
    ASSERT_EQ(expected.triangles[i].v0, actual.triangles[i].v0) << label << " triangle " << i;
}

TEST(SahBuilders, SameTreeForEveryThreadCount) {
  const TriangleMesh mesh = parallel_scene();
  for (Kind kind : {Kind::median, Kind::binned, Kind::sweep}) {
    const Bvh2 serial = build_tree(kind, mesh, 1);
    for (unsigned threads : {2u, 4u, 0u})
      expect_identical(serial, build_tree(kind, mesh, threads),
                       std::string(to_string(kind)) + " threads " + std::to_string(threads));
  }
}

// Walks the subtree below `index` checking the serial depth-first layout: a
// node's descendants are its child pair, then the left child's descendants,
// then the right child's, each block contiguous; leaves take the triangles in
// order. Returns the number of descendants.
struct LayoutWalk {
  const Bvh2& bvh;
  std::uint32_t next_triangle = 0;

  std::size_t descendants(std::uint32_t index, std::size_t first_free) {
    const Bvh2Node& node = bvh.nodes.at(index);
    if (node.is_leaf()) {
      EXPECT_EQ(node.first_index, next_triangle) << "leaf " << index << " out of leaf order";
      next_triangle = node.first_index + node.triangle_count;
      return 0;
    }
    const std::uint32_t left = node.first_index;
    EXPECT_GT(left, index);
    EXPECT_EQ(left, first_free) << "children of node " << index << " not next in depth-first order";
    if (left != first_free || left + 1 >= bvh.nodes.size()) return 0;
    const std::size_t below_left = descendants(left, first_free + 2);
    const std::size_t below_right = descendants(left + 1, first_free + 2 + below_left);
    return 2 + below_left + below_right;
  }
};

void expect_depth_first(const Bvh2& bvh, const TriangleMesh& mesh, const std::string& label) {
  ASSERT_FALSE(bvh.nodes.empty()) << label;
  LayoutWalk walk{bvh};
  EXPECT_EQ(1 + walk.descendants(0, 1), bvh.nodes.size()) << label << ": nodes outside the tree";
  EXPECT_EQ(walk.next_triangle, bvh.triangles.size()) << label;
  // Every valid triangle exactly once, and the stored corners are its own.
  const MeshValidation validation = mesh.validate();
  std::vector<std::uint32_t> valid;
  for (std::uint32_t i = 0; i < mesh.triangle_count(); ++i)
    if (validation.flags[i] == TriangleFlag::valid) valid.push_back(i);
  std::vector<std::uint32_t> ids = bvh.triangle_ids;
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, valid) << label;
  for (std::size_t i = 0; i < bvh.triangles.size(); ++i)
    ASSERT_EQ(bvh.triangles[i].v1, mesh.vertices(bvh.triangle_ids[i]).v1) << label << " triangle " << i;
}

TEST(SahBuilders, DepthFirstLayoutAndLeafRules) {
  const TriangleMesh mesh = parallel_scene();
  BuildOptions options;
  for (Kind kind : {Kind::median, Kind::binned, Kind::sweep}) {
    for (unsigned threads : {1u, 2u}) {
      const std::string label = std::string(to_string(kind)) + " threads " + std::to_string(threads);
      const Bvh2 bvh = build_tree(kind, mesh, threads, options);
      expect_depth_first(bvh, mesh, label);
      const Bvh2Shape shape = measure_shape(bvh, 1, 1);
      EXPECT_LE(shape.max_leaf_triangles, kind == Kind::median ? options.max_leaf_size : options.sah_max_leaf_size)
          << label;
      EXPECT_LE(shape.max_depth, options.max_depth) << label;
    }
  }
}

TEST(SahBuilders, SweepHonoursDepthLimitAndLeafSize) {
  const TriangleMesh mesh = gen::uniform_triangles(5000, 8);
  BuildOptions options;
  options.max_depth = 6;
  Bvh2 bvh = SweepSahBuilder(options).build(mesh);
  expect_depth_first(bvh, mesh, "sweep depth 6");
  EXPECT_LE(measure_shape(bvh, 1, 1).max_depth, 6u);
  options.max_depth = 64;
  for (unsigned leaf_size : {1u, 3u}) {
    options.sah_max_leaf_size = leaf_size;
    bvh = SweepSahBuilder(options).build(mesh);
    EXPECT_LE(measure_shape(bvh, 1, 1).max_leaf_triangles, leaf_size);
  }
}

TEST(SahBuilders, SweepCostsNoMoreThanBinnedOnClusteredScenes) {
  // Not a theorem (both are greedy), but evaluating every position instead
  // of 16 bin boundaries must not lose on scenes like these.
  for (std::uint64_t seed : {3u, 9u}) {
    const TriangleMesh mesh = gen::clustered_triangles(30000, seed);
    const double binned = measure_shape(build_tree(Kind::binned, mesh, 1), 1, 1).sah_cost;
    const double sweep = measure_shape(build_tree(Kind::sweep, mesh, 1), 1, 1).sah_cost;
    EXPECT_LE(sweep, binned) << "seed " << seed;
    EXPECT_GT(sweep, 0.0);
  }
}

Aabb triangle_box(const TriangleMesh& mesh, std::uint32_t id) {
  Aabb box;
  for (std::uint32_t vertex : mesh.indices[id]) box.extend(mesh.positions[vertex]);
  return box;
}

// The triangles below a node, gathered from its leaves.
void collect(const Bvh2& bvh, std::uint32_t index, std::vector<std::uint32_t>& ids) {
  const Bvh2Node& node = bvh.nodes[index];
  if (node.is_leaf()) {
    ids.insert(ids.end(), bvh.triangle_ids.begin() + node.first_index,
               bvh.triangle_ids.begin() + node.first_index + node.triangle_count);
    return;
  }
  collect(bvh, node.first_index, ids);
  collect(bvh, node.first_index + 1, ids);
}

double split_cost(const TriangleMesh& mesh, const std::vector<std::uint32_t>& left,
                  const std::vector<std::uint32_t>& right) {
  Aabb left_box, right_box, node_box;
  for (std::uint32_t id : left) left_box.extend(triangle_box(mesh, id));
  for (std::uint32_t id : right) right_box.extend(triangle_box(mesh, id));
  node_box.extend(left_box);
  node_box.extend(right_box);
  return 1.0 + (double(left_box.half_area()) * double(left.size()) + double(right_box.half_area()) * double(right.size())) /
                   double(node_box.half_area());
}

TEST(SahBuilders, SweepRootSplitIsTheBestOfEveryPosition) {
  // Brute force, independent of the builder: every prefix of the triangles
  // sorted by centroid on each axis, its boxes computed from scratch.
  const TriangleMesh mesh = gen::clustered_triangles(300, 17);
  // Centroids as the builders take them (halved before adding), ties by index.
  const auto centroid = [&](std::uint32_t id, int axis) {
    const Aabb box = triangle_box(mesh, id);
    return box.min[axis] * 0.5f + box.max[axis] * 0.5f;
  };
  std::vector<std::uint32_t> ids(mesh.triangle_count());
  double best = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    std::iota(ids.begin(), ids.end(), 0u);
    std::stable_sort(ids.begin(), ids.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return centroid(a, axis) < centroid(b, axis); });
    for (std::size_t k = 1; k < ids.size(); ++k) {
      const std::vector<std::uint32_t> left(ids.begin(), ids.begin() + std::ptrdiff_t(k));
      const std::vector<std::uint32_t> right(ids.begin() + std::ptrdiff_t(k), ids.end());
      best = std::min(best, split_cost(mesh, left, right));
    }
  }
  const Bvh2 bvh = build_tree(Kind::sweep, mesh, 1);
  ASSERT_FALSE(bvh.nodes[0].is_leaf());
  std::vector<std::uint32_t> left, right;
  collect(bvh, bvh.nodes[0].first_index, left);
  collect(bvh, bvh.nodes[0].first_index + 1, right);
  EXPECT_NEAR(split_cost(mesh, left, right), best, best * 1e-5);
  // Binning can only match it or do worse.
  const Bvh2 binned = build_tree(Kind::binned, mesh, 1);
  left.clear();
  right.clear();
  collect(binned, binned.nodes[0].first_index, left);
  collect(binned, binned.nodes[0].first_index + 1, right);
  EXPECT_GE(split_cost(mesh, left, right), best * (1 - 1e-5));
}

TEST(SahBuilders, EmptyAndTinyMeshes) {
  TriangleMesh empty;
  for (Kind kind : {Kind::median, Kind::binned, Kind::sweep}) {
    EXPECT_TRUE(build_tree(kind, empty, 2).nodes.empty());
    TriangleMesh square;
    test::add_square_z(square, 0, 0, 1, 1, 0);
    const Bvh2 bvh = build_tree(kind, square, 2);
    expect_depth_first(bvh, square, to_string(kind));
  }
}

}  // namespace
}  // namespace rtaccel::bvh
