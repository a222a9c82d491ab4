// The animation section: the motions, the threshold table on made-up
// frames, and `rtaccel bench --quick` end to end (its animation section,
// per-frame records and chart). Speed is never asserted.
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bench/animation.hpp"
#include "bench/bench.hpp"
#include "bench/embree_tracer.hpp"
#include "bench/line_chart.hpp"
#include "bench/motion_run.hpp"
#include "bench/motions.hpp"
#include "bench/threshold_choice.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/scene.hpp"
#include "rtaccel/naive/naive.hpp"

namespace {

namespace bench = rtaccel::bench;
using bench::Json;

TEST(Motions, StartAtRestAndMove) {
  const rtaccel::TriangleMesh sphere = rtaccel::gen::displaced_sphere(4);
  const bench::Motion twist = bench::twist_motion(sphere);
  std::vector<rtaccel::Vec3f> positions;
  twist.positions(0.0, positions);
  ASSERT_EQ(positions.size(), sphere.positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    EXPECT_NEAR(positions[i].x, sphere.positions[i].x, 1e-6f);
    EXPECT_NEAR(positions[i].z, sphere.positions[i].z, 1e-6f);
  }
  twist.positions(1.0, positions);
  EXPECT_EQ(twist.rest.indices, sphere.indices);

  const bench::Motion explode = bench::explode_motion(sphere, 1);
  EXPECT_EQ(explode.rest.triangle_count(), sphere.triangle_count());
  EXPECT_EQ(explode.rest.positions.size(), 3 * sphere.triangle_count());  // a soup
  explode.positions(1.0, positions);
  const rtaccel::Aabb before = explode.rest.bounds();
  rtaccel::TriangleMesh moved = explode.rest;
  moved.positions = positions;
  const rtaccel::Aabb after = moved.bounds();
  EXPECT_GT(after.extent().x, 2 * before.extent().x);  // flown apart
  EXPECT_EQ(moved.count_valid(), sphere.triangle_count());
  EXPECT_THROW(bench::make_motion("wobble", sphere, 1), std::invalid_argument);
}

// Two thresholds over three frames: 1.1 rebuilds every frame (slow updates,
// fast traces), 3 never (fast updates, slow traces).
Json made_up_motion() {
  Json motion;
  motion["per_frame"] = Json::array();
  for (int frame = 1; frame <= 3; ++frame) {
    Json record;
    // threshold_track names the default threshold's track "policy".
    record[bench::threshold_track(1.1)] = {{"update_ms", 30.0}, {"mrays_per_s", 10.0}, {"rebuilt", true}};
    record[bench::threshold_track(3.0)] = {{"update_ms", 1.0}, {"mrays_per_s", 5.0}, {"rebuilt", false}};
    record["refit"] = record[bench::threshold_track(3.0)];
    record["rebuild"] = record[bench::threshold_track(1.1)];
    motion["per_frame"].push_back(record);
  }
  return motion;
}

// Refit is exact: after every frame of both motions, a scene that only
// refits and one under the default policy return naive's hits on the
// deformed mesh, bit for bit (the structures' guarantee, kept by the pad
// that refit keeps on the node boxes).
TEST(Motions, RefittedScenesMatchNaiveOnEveryFrame) {
  const rtaccel::TriangleMesh sphere = rtaccel::gen::displaced_sphere(4);
  for (const std::string name : {"twist", "explode"}) {
    const bench::Motion motion = bench::make_motion(name, sphere, 3);
    std::vector<rtaccel::Vec3f> positions = motion.rest.positions;
    rtaccel::MeshView view;
    view.vertices = &positions[0].x;
    view.vertex_count = positions.size();
    view.indices = motion.rest.indices[0].data();
    view.triangle_count = motion.rest.indices.size();
    rtaccel::SceneOptions refit_only, policy;
    refit_only.rebuild.mode = rtaccel::RebuildPolicy::Mode::always_refit;
    rtaccel::Scene refitted(refit_only), by_policy(policy);
    refitted.add_mesh(view);
    by_policy.add_mesh(view);
    refitted.commit();
    by_policy.commit();
    constexpr int kFrames = 24;
    std::size_t refits = 0, hits = 0;
    for (int frame = 1; frame <= kFrames; ++frame) {
      motion.positions(double(frame) / kFrames, positions);
      refitted.vertices_changed(0);
      by_policy.vertices_changed(0);
      refitted.commit();
      by_policy.commit();
      refits += refitted.stats().refits;
      rtaccel::TriangleMesh deformed = motion.rest;
      deformed.positions = positions;
      const auto reference = rtaccel::naive::TriangleList::build(deformed);
      const auto generator = rtaccel::make_accelerator(deformed, {});
      rtaccel::gen::RayOptions options;
      options.width = 24;
      options.height = 24;
      options.seed = static_cast<std::uint64_t>(frame);
      for (const auto kind : {rtaccel::gen::RayKind::primary, rtaccel::gen::RayKind::diffuse}) {
        for (const rtaccel::Ray& ray : rtaccel::gen::generate_rays(kind, deformed, *generator, options)) {
          const rtaccel::Hit want = reference.intersect(ray);
          hits += want.is_hit();
          for (const rtaccel::Scene* scene : {&refitted, &by_policy}) {
            const rtaccel::Hit got = scene->intersect(ray);
            ASSERT_EQ(got.prim, want.prim) << name << " frame " << frame;
            ASSERT_EQ(got.t, want.t) << name << " frame " << frame;
            ASSERT_EQ(got.u, want.u) << name << " frame " << frame;
            ASSERT_EQ(scene->occluded(ray), want.is_hit()) << name << " frame " << frame;
          }
        }
      }
    }
    EXPECT_EQ(refits, std::size_t(kFrames)) << name;
    EXPECT_GT(hits, std::size_t(kFrames) * 100) << name;
  }
}

TEST(ThresholdTable, ChargesUpdatesAndTheRayBudget) {
  // 1M rays: 1.1 costs 3 * (30 + 100) ms, 3 costs 3 * (1 + 200) ms.
  const Json table = bench::threshold_table(made_up_motion(), {1.1, 3.0}, 1e6);
  ASSERT_EQ(table["rows"].size(), 4u);
  EXPECT_DOUBLE_EQ(table["rows"][0]["total_ms"].get<double>(), 390.0);
  EXPECT_EQ(table["rows"][0]["rebuilds"], 3);
  EXPECT_DOUBLE_EQ(table["rows"][1]["total_ms"].get<double>(), 603.0);
  EXPECT_DOUBLE_EQ(table["best_max_sah_growth"].get<double>(), 1.1);
  // At a quarter of the budget rebuilding no longer pays: 3 * (1 + 50) < 3 * (30 + 25).
  EXPECT_DOUBLE_EQ(table["best_by_budget"][1]["ray_budget"].get<double>(), 0.25e6);
  EXPECT_DOUBLE_EQ(table["best_by_budget"][1]["best_max_sah_growth"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(table["best_by_budget"][3]["best_max_sah_growth"].get<double>(), 1.1);
}

TEST(Animation, RunsWithTheDefaultScenesOnly) {
  bench::BenchConfig config;
  EXPECT_TRUE(bench::animation_wanted(config));
  config.scenes = {"uniform:100"};
  EXPECT_FALSE(bench::animation_wanted(config));
  config.animation.enabled = true;
  EXPECT_TRUE(bench::animation_wanted(config));
  config.scenes.clear();
  config.animation.enabled = false;
  EXPECT_FALSE(bench::animation_wanted(config));
  bench::AnimationConfig bad;
  bad.thresholds = {0.5};
  EXPECT_THROW(bench::check_animation_config(bad), rtaccel::InvalidOptions);
  bad = {};
  bad.motions = {"wobble"};
  EXPECT_THROW(bench::check_animation_config(bad), rtaccel::InvalidOptions);
}

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(Animation, QuickRunWritesPerFrameRecords) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("rtaccel_animation_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // Embree, where built, is measured only when --accels names it.
  const std::string accels = bench::embree_available() ? "naive,bvh8,embree" : "naive,bvh8";
  const std::string command = std::string("cd ") + dir.string() + " && CI=1 " + RTACCEL_CLI_PATH +
                              " bench --quick --animation --scenes sphere:4 --accels " + accels +
                              " --width 8 --height 8 --no-embree-avx2 --out res >stdout.txt 2>stderr.txt";
  ASSERT_EQ(std::system(command.c_str()), 0) << read_file(dir / "stderr.txt");
  const Json result = Json::parse(read_file(dir / "res" / "bench.json"));
  ASSERT_TRUE(result.contains("animation"));
  const Json& animation = result["animation"];
  const bench::AnimationConfig quick = bench::quick_animation_config();
  ASSERT_EQ(animation["motions"].size(), quick.motions.size());
  const Json& motion = animation["motions"][0];
  EXPECT_EQ(motion["motion"], quick.motions[0]);
  EXPECT_EQ(motion["frames"], quick.frames);
  ASSERT_EQ(motion["per_frame"].size(), quick.frames);
  for (std::size_t f = 0; f < motion["per_frame"].size(); ++f) {
    const Json& record = motion["per_frame"][f];
    EXPECT_EQ(record["frame"], f + 1);
    for (const char* track : {"refit", "rebuild", "policy"}) {
      SCOPED_TRACE(track);
      ASSERT_TRUE(record.contains(track));
      EXPECT_GT(record[track]["update_ms"].get<double>(), 0.0);
      EXPECT_GT(record[track]["mrays_per_s"].get<double>(), 0.0);
      EXPECT_GT(record[track]["sah_growth"].get<double>(), 0.0);
    }
    EXPECT_TRUE(record["rebuild"]["rebuilt"].get<bool>());
    EXPECT_FALSE(record["refit"]["rebuilt"].get<bool>());
    EXPECT_EQ(record.contains("embree_refit"), bench::embree_available());
  }
  ASSERT_FALSE(motion["agreement"].empty());
  for (const Json& check : motion["agreement"]) {
    for (const char* track : {"refit", "rebuild", "policy"}) {
      EXPECT_EQ(check[track]["sample_hit_mismatches"], 0) << track;
      EXPECT_EQ(check[track]["sample_prim_mismatches"], 0) << track;
    }
  }
  EXPECT_TRUE(motion["thresholds"]["best_max_sah_growth"].is_number());
  EXPECT_EQ(motion["thresholds"]["rows"].size(), quick.thresholds.size() + 2);

  const std::string chart = motion["chart_image"].get<std::string>();
  int w = 0, h = 0, n = 0;
  unsigned char* pixels = stbi_load((dir / "res" / chart).string().c_str(), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr) << chart;
  stbi_image_free(pixels);
  EXPECT_EQ(w, int(bench::LineChart{}.width));

  const Json& forest = animation["forest"];
  EXPECT_EQ(forest["instances"], quick.forest_instances);
  ASSERT_EQ(forest["per_frame"].size(), quick.forest_frames);
  EXPECT_GT(forest["instanced_triangles"].get<std::size_t>(), forest["mesh_triangles"].get<std::size_t>());
  EXPECT_GT(forest["rtaccel"]["bytes"].get<std::size_t>(), 0u);
  EXPECT_GT(forest["rtaccel"]["mean_mrays_per_s"]["shadow"].get<double>(), 0.0);

  const std::string report = read_file(dir / "res" / "report.md");
  EXPECT_NE(report.find("## Animation"), std::string::npos);
  EXPECT_NE(report.find("(" + chart + ")"), std::string::npos);
  EXPECT_NE(read_file(dir / "stdout.txt").find("Best max_sah_growth"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
