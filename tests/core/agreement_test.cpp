// Every accelerator against the naive reference on generated scenes and ray
// sets: the answer comes from a structure with no acceleration at all.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

struct SceneCase {
  std::string kind;  // "uniform" or "clustered"
  std::size_t triangles;
  std::uint64_t seed;
  TriangleTest test = TriangleTest::watertight;
};

std::string case_name(const SceneCase& scene) {
  std::string name = scene.kind + "_" + std::to_string(scene.triangles) + "_seed" + std::to_string(scene.seed);
  return scene.test == TriangleTest::watertight ? name : name + "_moller_trumbore";
}

// The reference answer with the same triangle test the structures use.
Hit reference_hit(const naive::TriangleList& list, TriangleTest test, const Ray& ray) {
  return test == TriangleTest::watertight ? list.intersect<WatertightTest>(ray) : list.intersect<MollerTrumboreTest>(ray);
}
bool reference_occluded(const naive::TriangleList& list, TriangleTest test, const Ray& ray) {
  return test == TriangleTest::watertight ? list.occluded<WatertightTest>(ray) : list.occluded<MollerTrumboreTest>(ray);
}

TriangleMesh make_scene(const SceneCase& scene) {
  return scene.kind == "uniform" ? gen::uniform_triangles(scene.triangles, scene.seed)
                                 : gen::clustered_triangles(scene.triangles, scene.seed);
}

// Compares a structure's closest hits with the reference. Every structure
// gives the same answer (closest distance, and the lowest triangle index
// among exact ties; see is_preferred_hit), so hits must match exactly.
void expect_same_closest_hits(const std::vector<Hit>& expected, const std::vector<Hit>& actual,
                              const std::string& label) {
  ASSERT_EQ(expected.size(), actual.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < expected.size() && mismatches < 10; ++i) {
    const Hit& want = expected[i];
    const Hit& got = actual[i];
    if (want.prim != got.prim || want.t != got.t || want.u != got.u || want.v != got.v) {
      ADD_FAILURE() << label << " ray " << i << ": prim " << got.prim << " t " << got.t << " vs reference prim "
                    << want.prim << " t " << want.t;
      ++mismatches;
    }
  }
}

class AgreesWithNaive : public ::testing::TestWithParam<SceneCase> {};

TEST_P(AgreesWithNaive, OnEveryRayKind) {
  const SceneCase scene = GetParam();
  const TriangleMesh mesh = make_scene(scene);
  const auto reference_structure = naive::TriangleList::build(mesh);
  auto generator_accel = test::build(mesh, "bvh-sah", 0);

  std::vector<std::unique_ptr<Accelerator>> accels;
  for (const std::string& name : accelerator_names()) {
    if (name == "naive") continue;
    BuildOptions options;
    options.accel = name;
    options.triangle_test = scene.test;
    accels.push_back(make_accelerator(mesh, options));
  }

  gen::RayOptions ray_options;
  ray_options.width = 100;  // 100 x 100 = 10,000 rays of each kind
  ray_options.height = 100;
  ray_options.seed = scene.seed;
  for (gen::RayKind kind : {gen::RayKind::primary, gen::RayKind::diffuse, gen::RayKind::shadow, gen::RayKind::random}) {
    const std::vector<Ray> rays = gen::generate_rays(kind, mesh, *generator_accel, ray_options);
    ASSERT_EQ(rays.size(), 10000u);
    std::vector<Hit> expected(rays.size());
    std::vector<std::uint8_t> expected_occluded(rays.size());
    std::size_t reference_hits = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      expected[i] = reference_hit(reference_structure, scene.test, rays[i]);
      expected_occluded[i] = reference_occluded(reference_structure, scene.test, rays[i]) ? 1 : 0;
      reference_hits += expected[i].is_hit();
      ASSERT_EQ(expected[i].is_hit(), expected_occluded[i] == 1);
    }
    // A ray set that never hits (or always hits) would test little.
    if (kind != gen::RayKind::shadow) {
      EXPECT_GT(reference_hits, rays.size() / 100) << gen::to_string(kind);
    }
    for (const auto& accel : accels) {
      const std::string label = accel->stats().accel + " " + gen::to_string(kind);
      EXPECT_EQ(accel->stats().triangle_test, to_string(scene.test));
      expect_same_closest_hits(expected, test::trace_closest(*accel, rays), label);
      EXPECT_EQ(test::trace_any(*accel, rays), expected_occluded) << label;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(GeneratedScenes, AgreesWithNaive,
                         ::testing::Values(SceneCase{"uniform", 2000, 1}, SceneCase{"uniform", 5000, 2},
                                           SceneCase{"uniform", 1000, 3}, SceneCase{"clustered", 2000, 1},
                                           SceneCase{"clustered", 5000, 2}, SceneCase{"clustered", 1000, 3},
                                           SceneCase{"uniform", 2000, 4, TriangleTest::moller_trumbore},
                                           SceneCase{"clustered", 2000, 4, TriangleTest::moller_trumbore}),
                         [](const auto& test_info) { return case_name(test_info.param); });

TEST(BatchQueries, ResultsAreIdenticalForEveryThreadCount) {
  const TriangleMesh mesh = gen::clustered_triangles(20000, 7);
  auto generator_accel = test::build(mesh, "bvh-sah", 1);
  gen::RayOptions ray_options;
  ray_options.width = 128;
  ray_options.height = 96;
  const auto rays = gen::generate_rays(gen::RayKind::diffuse, mesh, *generator_accel, ray_options);
  for (const std::string& name : accelerator_names()) {
    if (name == "naive") continue;
    auto one_thread = test::build(mesh, name, 1);
    const auto hits_one = test::trace_closest(*one_thread, rays);
    const auto occluded_one = test::trace_any(*one_thread, rays);
    for (unsigned threads : {2u, 3u, 0u}) {
      auto many = test::build(mesh, name, threads);
      const auto hits_many = test::trace_closest(*many, rays);
      ASSERT_EQ(hits_many.size(), hits_one.size());
      for (std::size_t i = 0; i < rays.size(); ++i) {
        ASSERT_EQ(hits_many[i].prim, hits_one[i].prim) << name << " threads " << threads << " ray " << i;
        ASSERT_EQ(hits_many[i].t, hits_one[i].t) << name << " threads " << threads << " ray " << i;
      }
      EXPECT_EQ(test::trace_any(*many, rays), occluded_one) << name << " threads " << threads;
    }
  }
}

}  // namespace
}  // namespace rtaccel
