// Embree's query forms in the bench (embree_query_forms.hpp): every packet
// and stream form returns rtcIntersect1's answers, hits mapped back to the
// mesh's triangles, on ray counts whose tasks end in partial packets; and
// the pieces of the goal table's timing that need no speed to test: the
// probe's blocks, one ray per call, the interleaved rounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/embree_tracer.hpp"
#include "bench/goal_probe.hpp"
#include "bench/interleaved_timing.hpp"
#include "bench/one_ray_per_call.hpp"
#include "rtaccel/accelerator.hpp"
#include "rtaccel/gen/ray_generators.hpp"

namespace {

namespace bench = rtaccel::bench;
using bench::EmbreeQuery;
using rtaccel::Hit;
using rtaccel::Ray;

// 37 x 29 = 1,073 rays: neither a multiple of 8 or 16 nor of a task's 256,
// so every form meets partial packets and streams.
constexpr unsigned kWidth = 37, kHeight = 29;

struct SceneRays {
  rtaccel::TriangleMesh mesh;
  std::vector<Ray> primary, diffuse, shadow;
};

SceneRays scene_rays(const std::string& spec) {
  SceneRays made;
  made.mesh = bench::load_scene(spec);
  rtaccel::BuildOptions build;
  build.accel = "bvh-sah";
  const auto generator = rtaccel::make_accelerator(made.mesh, build);
  rtaccel::gen::RayOptions options;
  options.width = kWidth;
  options.height = kHeight;
  made.primary = rtaccel::gen::generate_rays(rtaccel::gen::RayKind::primary, made.mesh, *generator, options);
  made.diffuse = rtaccel::gen::generate_rays(rtaccel::gen::RayKind::diffuse, made.mesh, *generator, options);
  made.shadow = rtaccel::gen::generate_rays(rtaccel::gen::RayKind::shadow, made.mesh, *generator, options);
  return made;
}

// The same answer: hit or miss, and a hit's triangle, distance and
// barycentrics (a packet's arithmetic may round its last bits apart).
void expect_same_hits(const std::vector<Hit>& got, const std::vector<Hit>& want) {
  ASSERT_EQ(got.size(), want.size());
  std::size_t hits = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("ray " + std::to_string(i));
    ASSERT_EQ(got[i].is_hit(), want[i].is_hit());
    if (!want[i].is_hit()) continue;
    ++hits;
    EXPECT_EQ(got[i].prim, want[i].prim);
    EXPECT_NEAR(got[i].t, want[i].t, 1e-5f * std::fabs(want[i].t));
    EXPECT_NEAR(got[i].u, want[i].u, 1e-4f);
    EXPECT_NEAR(got[i].v, want[i].v, 1e-4f);
  }
  EXPECT_GT(hits, 0u) << "the rays should hit the mesh";
}

class EmbreeForms : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!bench::embree_available()) GTEST_SKIP() << "built without Embree";
  }
};

TEST_P(EmbreeForms, EveryFormAnswersAsRtcIntersect1) {
  const SceneRays rays = scene_rays(GetParam());
  for (const char* device_config : {"", "isa=avx2"}) {
    for (bool robust : {false, true}) {
      SCOPED_TRACE(std::string(device_config) + (robust ? " robust" : ""));
      bench::EmbreeOptions options;
      options.device_config = device_config;
      options.quality = "high";
      options.robust = robust;
      const auto scene = bench::make_embree_scene(rays.mesh, options);
      ASSERT_TRUE(scene->supports(EmbreeQuery::single));
      std::vector<Hit> primary(rays.primary.size()), diffuse(rays.diffuse.size());
      std::vector<std::uint8_t> shadow(rays.shadow.size());
      scene->intersect(EmbreeQuery::single, 1, rays.primary, primary);
      scene->intersect(EmbreeQuery::single, 1, rays.diffuse, diffuse);
      scene->occluded(EmbreeQuery::single, 1, rays.shadow, shadow);
      EXPECT_GT(std::count(shadow.begin(), shadow.end(), std::uint8_t{1}), 0);
      EXPECT_GT(std::count(shadow.begin(), shadow.end(), std::uint8_t{0}), 0);
      for (EmbreeQuery query : bench::all_embree_queries()) {
        if (!scene->supports(query)) continue;
        for (unsigned threads : {1u, 2u}) {
          SCOPED_TRACE(std::string(bench::to_string(query)) + ", " + std::to_string(threads) + " threads");
          const auto tracer = bench::embree_accelerator(scene, query, threads);
          std::vector<Hit> hits(rays.primary.size());
          tracer->intersect(rays.primary, hits);
          expect_same_hits(hits, primary);
          hits.assign(rays.diffuse.size(), Hit{});
          tracer->intersect(rays.diffuse, hits);
          expect_same_hits(hits, diffuse);
          std::vector<std::uint8_t> blocked(rays.shadow.size(), 2);
          tracer->occluded(rays.shadow, blocked);
          EXPECT_EQ(blocked, shadow);
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, EmbreeForms, ::testing::Values("sphere:10", "uniform:2000", "clustered:2000:7"),
                         [](const ::testing::TestParamInfo<std::string>& scene) { return scene.param.substr(0, scene.param.find(':')); });

TEST(EmbreeQueryNames, RoundTripAndRejectUnknown) {
  for (EmbreeQuery query : bench::all_embree_queries()) {
    EXPECT_EQ(bench::parse_embree_query(bench::to_string(query)), query);
  }
  EXPECT_EQ(bench::all_embree_queries().size(), 5u);
  EXPECT_THROW(bench::parse_embree_query("packet4"), std::invalid_argument);
}

TEST(EmbreeQueryNames, AFormTheDeviceLacksIsRefused) {
  if (!bench::embree_available()) GTEST_SKIP() << "built without Embree";
  const rtaccel::TriangleMesh mesh = bench::load_scene("sphere:4");
  bench::EmbreeOptions options;
  options.device_config = "isa=sse4.2";  // no 8- or 16-wide packets
  const auto scene = bench::make_embree_scene(mesh, options);
  ASSERT_FALSE(scene->supports(EmbreeQuery::packet16));
  EXPECT_THROW(bench::embree_accelerator(scene, EmbreeQuery::packet16, 1), std::invalid_argument);
  std::vector<Ray> rays(3, Ray{{0, 0, 5}, 0.0f, {0, 0, -1}, INFINITY});
  std::vector<Hit> hits(rays.size());
  EXPECT_THROW(scene->intersect(EmbreeQuery::packet16, 1, rays, hits), std::invalid_argument);
  options.query = EmbreeQuery::packet16;
  EXPECT_THROW(bench::make_embree_tracer(mesh, options), std::invalid_argument);
}

TEST(ProbeBlocks, FourAlignedBlocksOrTheWholeSet) {
  using Blocks = std::vector<std::pair<std::size_t, std::size_t>>;
  EXPECT_EQ(bench::probe_blocks(1000, 8192), (Blocks{{0, 1000}}));
  EXPECT_EQ(bench::probe_blocks(8192, 8192), (Blocks{{0, 8192}}));
  const Blocks blocks = bench::probe_blocks(65536, 8192);
  ASSERT_EQ(blocks.size(), 4u);
  std::size_t total = 0, previous_end = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const auto [begin, end] = blocks[b];
    EXPECT_EQ(begin % 256, 0u);
    EXPECT_EQ(end - begin, 2048u);
    EXPECT_GE(begin, previous_end);
    // Centred in its quarter.
    EXPECT_LE(begin, (2 * b + 1) * 65536 / 8);
    EXPECT_GE(end, (2 * b + 1) * 65536 / 8);
    previous_end = end;
    total += end - begin;
  }
  EXPECT_EQ(total, 8192u);
  for (std::size_t count : {10000u, 9000u, 262144u}) {
    SCOPED_TRACE(count);
    std::size_t previous = 0;
    for (const auto& [begin, end] : bench::probe_blocks(count, 8192)) {
      EXPECT_GE(begin, previous);
      EXPECT_LT(begin, end);
      EXPECT_LE(end, count);
      previous = end;
    }
  }
  EXPECT_EQ(bench::probe_blocks(100, 10).size(), 4u);
}

TEST(OneRayPerCall, AnswersAsTheBatch) {
  const SceneRays rays = scene_rays("sphere:10");
  const auto accel = rtaccel::make_accelerator(rays.mesh, rtaccel::BuildOptions{});
  for (unsigned threads : {1u, 2u}) {
    const bench::OneRayPerCall single(*accel, threads);
    std::vector<Hit> batch(rays.diffuse.size()), one(rays.diffuse.size());
    accel->intersect(rays.diffuse, batch);
    single.intersect(rays.diffuse, one);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      EXPECT_EQ(one[i].prim, batch[i].prim);
      EXPECT_EQ(one[i].t, batch[i].t);
    }
    std::vector<std::uint8_t> batch_blocked(rays.shadow.size()), one_blocked(rays.shadow.size());
    accel->occluded(rays.shadow, batch_blocked);
    single.occluded(rays.shadow, one_blocked);
    EXPECT_EQ(one_blocked, batch_blocked);
  }
  std::vector<Hit> too_few(1);
  EXPECT_THROW(bench::OneRayPerCall(*accel, 1).intersect(rays.primary, too_few), std::invalid_argument);
}

TEST(InterleavedTiming, EveryTracerRunsEachRoundAndAnswersAreKept) {
  const SceneRays rays = scene_rays("sphere:10");
  const auto accel = rtaccel::make_accelerator(rays.mesh, rtaccel::BuildOptions{});
  const bench::OneRayPerCall single(*accel, 1);
  const std::vector<const rtaccel::Accelerator*> tracers = {accel.get(), &single};
  const std::vector<std::size_t> sample = {0, 5, 500, 1072};
  const auto timed = bench::time_interleaved(tracers, rays.diffuse, true, 3, 1e9, sample);
  ASSERT_EQ(timed.size(), 2u);
  std::vector<Hit> hits(rays.diffuse.size());
  accel->intersect(rays.diffuse, hits);
  const std::size_t hit_count =
      std::size_t(std::count_if(hits.begin(), hits.end(), [](const Hit& h) { return h.is_hit(); }));
  for (const bench::TimedRuns& runs : timed) {
    EXPECT_EQ(runs.times_ms.size(), 3u);
    EXPECT_EQ(runs.hits, hit_count);
    ASSERT_EQ(runs.answers.hit.size(), sample.size());
    for (std::size_t j = 0; j < sample.size(); ++j) EXPECT_EQ(runs.answers.prim[j], hits[sample[j]].prim);
    EXPECT_GT(bench::median_mrays_per_s(runs, rays.diffuse.size()), 0.0);
    EXPECT_GE(bench::best_mrays_per_s(runs, rays.diffuse.size()), bench::median_mrays_per_s(runs, rays.diffuse.size()));
  }
  // A budget of nothing: one run each.
  const auto once = bench::time_interleaved(tracers, rays.shadow, false, 5, 0.0, {});
  for (const bench::TimedRuns& runs : once) EXPECT_EQ(runs.times_ms.size(), 1u);
}

}  // namespace
