// The Morton (linear BVH) builder under the wide BVHs: its trees answer
// every ray as naive does, bit for bit, on scenes that stress a Morton
// curve (coincident centroids, one huge triangle among tiny ones, far-apart
// clusters), are the same tree on one thread and on two, and respect the
// leaf size and the depth limit.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rtaccel/bvh/morton_builder.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "rtaccel/saved_structure.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

// 300 copies of one triangle (every centroid equal), beside a sphere.
TriangleMesh coincident_and_sphere() {
  TriangleMesh mesh = gen::displaced_sphere(8);
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.push_back({2, 0, 0});
  mesh.positions.push_back({3, 0, 0});
  mesh.positions.push_back({2, 1, 0});
  for (int i = 0; i < 300; ++i) mesh.indices.push_back({base, base + 1, base + 2});
  return mesh;
}

// Two clusters 2^20 apart, and one triangle spanning both.
TriangleMesh far_clusters() {
  TriangleMesh mesh = gen::clustered_triangles(2000, 9);
  const std::size_t half = mesh.positions.size() / 2;
  for (std::size_t i = half; i < mesh.positions.size(); ++i) mesh.positions[i].x += 0x1p20f;
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.push_back({0, 0, 0});
  mesh.positions.push_back({0x1p20f, 0, 0.5f});
  mesh.positions.push_back({0, 1, 0});
  mesh.indices.push_back({base, base + 1, base + 2});
  return mesh;
}

// Centroids spread over more than FLT_MAX: their box's extent overflows.
TriangleMesh overflowing_extent() {
  TriangleMesh mesh = gen::uniform_triangles(200, 3);
  const float big = 3e38f;
  for (float x : {-big, big}) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.push_back({x, 0, 0});
    mesh.positions.push_back({x * 0.5f, 1, 0});
    mesh.positions.push_back({x, 0, 1});
    mesh.indices.push_back({base, base + 1, base + 2});
  }
  return mesh;
}

// Flat triangles whose planes lie a few denormals apart: along z the
// centroids' extent is so small that the grid's scale would overflow.
TriangleMesh denormal_extent() {
  TriangleMesh mesh;
  for (int i = 0; i < 40; ++i) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    const float x = float(i % 8) * 0.25f, y = float(i / 8) * 0.25f, z = 1e-44f * float(i % 3);
    mesh.positions.push_back({x, y, z});
    mesh.positions.push_back({x + 0.2f, y, z});
    mesh.positions.push_back({x, y + 0.2f, z});
    mesh.indices.push_back({base, base + 1, base + 2});
  }
  return mesh;
}

TEST(MortonBuilder, WideTreesAgreeWithNaiveBitForBit) {
  const std::vector<TriangleMesh> meshes = {gen::displaced_sphere(14), gen::uniform_triangles(3000, 2),
                                            coincident_and_sphere(), far_clusters(), overflowing_extent(),
                                            denormal_extent()};
  for (const char* accel : {"bvh4", "bvh8"}) {
    for (std::size_t m = 0; m < meshes.size(); ++m) {
      const TriangleMesh& mesh = meshes[m];
      const std::string what = std::string(accel) + " mesh " + std::to_string(m);
      BuildOptions options;
      options.accel = accel;
      options.wide_builder = "morton";
      options.threads = 1;
      const auto one_thread = make_accelerator(mesh, options);
      options.threads = 2;
      const auto two_threads = make_accelerator(mesh, options);
      EXPECT_EQ(save_structure(*one_thread), save_structure(*two_threads)) << what << ": the tree depends on threads";
      EXPECT_EQ(one_thread->stats().valid_triangles, mesh.validate().valid) << what;
      const auto reference = naive::TriangleList::build(mesh);
      const auto generator = test::build(mesh, "bvh-sah");
      gen::RayOptions ray_options;
      ray_options.width = 48;
      ray_options.height = 40;
      for (gen::RayKind kind : {gen::RayKind::primary, gen::RayKind::diffuse, gen::RayKind::random}) {
        const std::vector<Ray> rays = gen::generate_rays(kind, mesh, *generator, ray_options);
        const std::vector<Hit> hits = test::trace_closest(*two_threads, rays);
        const std::vector<std::uint8_t> occluded = test::trace_any(*two_threads, rays);
        std::size_t mismatches = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
          const Hit want = reference.intersect<WatertightTest>(rays[i]);
          const bool same =
              want.prim == hits[i].prim && want.t == hits[i].t && want.u == hits[i].u && want.v == hits[i].v;
          if ((!same || occluded[i] != (want.is_hit() ? 1 : 0)) && ++mismatches <= 3)
            ADD_FAILURE() << what << " " << gen::to_string(kind) << " ray " << i << ": prim " << hits[i].prim
                          << " vs naive " << want.prim;
        }
        EXPECT_EQ(mismatches, 0u) << what;
      }
    }
  }
}

TEST(MortonBuilder, LeavesAndDepth) {
  const TriangleMesh mesh = coincident_and_sphere();
  BuildOptions options;
  options.max_depth = 12;
  const bvh::Bvh2 tree = bvh::MortonBuilder(options, 4).build(mesh);
  ASSERT_FALSE(tree.nodes.empty());
  std::size_t leaf_triangles = 0;
  // Depth-first: children follow their parent; depth by walking.
  std::vector<std::pair<std::uint32_t, unsigned>> pending{{0, 0}};
  while (!pending.empty()) {
    const auto [index, depth] = pending.back();
    pending.pop_back();
    const bvh::Bvh2Node& node = tree.nodes[index];
    EXPECT_LE(depth, options.max_depth);
    if (node.is_leaf()) {
      // Only a leaf at the depth limit may hold more than four.
      if (depth < options.max_depth) {
        EXPECT_LE(node.triangle_count, 4u) << "leaf " << index;
      }
      leaf_triangles += node.triangle_count;
      continue;
    }
    pending.push_back({node.first_index, depth + 1});
    pending.push_back({node.first_index + 1, depth + 1});
  }
  EXPECT_EQ(leaf_triangles, mesh.validate().valid);
  EXPECT_EQ(tree.triangles.size(), leaf_triangles);
}

TEST(MortonBuilder, UnknownWideBuilderIsRejected) {
  BuildOptions options;
  options.wide_builder = "ploc";
  EXPECT_THROW(make_accelerator(test::make_cube(0, 1), options), InvalidOptions);
}

}  // namespace
}  // namespace rtaccel
