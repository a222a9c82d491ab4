// The goal table on tiny scenes: every Embree form and ISA measured
// (--embree-forms all) on 1 and 2 threads, every measurement's answers
// checked against naive's on the sample rays, the ratios consistent with the
// rates, and the default probe's choice among what it probed. Speed is never
// asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/embree_tracer.hpp"

namespace {

namespace bench = rtaccel::bench;
using bench::Json;

const std::vector<std::string> kScenes = {"sphere:10", "uniform:2000", "clustered:2000:7"};
const std::vector<std::string> kKinds = {"primary", "diffuse", "shadow"};

bench::BenchConfig tiny_config() {
  bench::BenchConfig config;
  config.scenes = kScenes;
  config.accels = {"naive", "bvh8", "embree"};
  config.width = 37;  // 1,073 rays: partial packets and tasks
  config.height = 29;
  config.repeat = 2;
  config.naive_sample = 300;
  config.write_files = false;
  return config;
}

// Embree's answers may differ from naive's on a ray through a shared edge
// (its non-robust test is not watertight); bvh8's may not.
void expect_agrees(const Json& measurement, bool exact) {
  ASSERT_TRUE(measurement.is_object());
  ASSERT_TRUE(measurement["sample_hit_mismatches"].is_number()) << measurement.dump();
  const std::size_t limit = exact ? 0 : 2;
  EXPECT_LE(measurement["sample_hit_mismatches"].get<std::size_t>(), limit) << measurement.dump();
  EXPECT_LE(measurement["sample_prim_mismatches"].get<std::size_t>(), limit) << measurement.dump();
  EXPECT_GT(measurement["mrays_per_s"].get<double>(), 0.0);
  EXPECT_GE(measurement["runs"].get<std::size_t>(), 1u);
}

class EveryForm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!bench::embree_available()) return;
    bench::BenchConfig config = tiny_config();
    config.goal.forms = bench::GoalConfig::Forms::all;
    config.goal.threads = {1, 2};
    result_ = new Json(bench::run_bench(config));
  }
  static void TearDownTestSuite() {
    delete result_;
    result_ = nullptr;
  }
  void SetUp() override {
    if (!bench::embree_available()) GTEST_SKIP() << "built without Embree";
  }
  static Json* result_;
};
Json* EveryForm::result_ = nullptr;

TEST_F(EveryForm, HasACellPerSceneKindAndThreadCount) {
  const Json& goal = (*result_)["config"]["goal"];
  EXPECT_EQ(goal["accel"], "bvh8");
  EXPECT_EQ(goal["threads"], Json({1, 2}));
  EXPECT_EQ(goal["embree_forms"], "all");
  EXPECT_EQ(goal["statistic"], "median");
  ASSERT_EQ((*result_)["scenes"].size(), kScenes.size());
  for (const Json& scene : (*result_)["scenes"]) {
    SCOPED_TRACE(scene["spec"].get<std::string>());
    ASSERT_TRUE(scene.contains("goal"));
    const Json& cells = scene["goal"]["cells"];
    ASSERT_EQ(cells.size(), 2 * kKinds.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      EXPECT_EQ(cells[c]["threads"].get<unsigned>(), c < kKinds.size() ? 1u : 2u);
      EXPECT_EQ(cells[c]["kind"], kKinds[c % kKinds.size()]);
    }
    // The run's own bvh8 (2 threads here, the machine's count or not) is
    // reused for its thread count; the other one is built.
    EXPECT_GE(scene["goal"]["accel_builds"].size(), 1u);
    // Four Embree builds: two devices, plain and robust.
    ASSERT_EQ(scene["goal"]["embree_builds"].size(), 4u);
    for (const Json& build : scene["goal"]["embree_builds"]) {
      EXPECT_EQ(build["build_quality"], "high");
      EXPECT_FALSE(build.contains("error")) << build.dump();
    }
  }
}

TEST_F(EveryForm, EveryFormTheDevicesRunIsMeasuredAndAgreesWithNaive) {
  for (const Json& scene : (*result_)["scenes"]) {
    SCOPED_TRACE(scene["spec"].get<std::string>());
    std::size_t native_forms = 0;  // per mode, over the devices
    for (const Json& build : scene["goal"]["embree_builds"]) {
      if (!build["robust"].get<bool>()) native_forms += 5 - build["lacks"].size();
    }
    for (const Json& cell : scene["goal"]["cells"]) {
      SCOPED_TRACE(cell["kind"].get<std::string>() + ", " + std::to_string(cell["threads"].get<unsigned>()) + " threads");
      expect_agrees(cell["accel"]["batch"], true);
      expect_agrees(cell["accel"]["single"], true);
      for (const char* variant : {"embree", "embree_robust"}) {
        SCOPED_TRACE(variant);
        const Json& embree = cell[variant];
        ASSERT_TRUE(embree.is_object());
        EXPECT_EQ(embree["forms"].size(), native_forms);
        EXPECT_EQ(embree["measured"], embree["forms"]);
        double fastest = 0;
        for (const Json& form : embree["forms"]) {
          SCOPED_TRACE(form["query"].get<std::string>() + " " + form["device_config"].get<std::string>());
          expect_agrees(form, false);
          fastest = std::max(fastest, form["mrays_per_s"].get<double>());
        }
        EXPECT_DOUBLE_EQ(embree["best"]["mrays_per_s"].get<double>(), fastest);
        EXPECT_EQ(embree["single"]["query"], "single");
      }
      const double batch = cell["accel"]["batch"]["mrays_per_s"].get<double>();
      const double single = cell["accel"]["single"]["mrays_per_s"].get<double>();
      EXPECT_DOUBLE_EQ(cell["batch_ratio"].get<double>(), batch / cell["embree"]["best"]["mrays_per_s"].get<double>());
      EXPECT_DOUBLE_EQ(cell["single_ratio"].get<double>(),
                       single / cell["embree"]["single"]["mrays_per_s"].get<double>());
      EXPECT_DOUBLE_EQ(cell["robust_batch_ratio"].get<double>(),
                       batch / cell["embree_robust"]["best"]["mrays_per_s"].get<double>());
    }
  }
}

TEST_F(EveryForm, TablesShowTheGoal) {
  const std::string table = bench::format_table(*result_);
  EXPECT_NE(table.find("goal table"), std::string::npos);
  EXPECT_NE(table.find("rtcIntersect1"), std::string::npos);
  EXPECT_NE(table.find("Goal: bvh8's batch"), std::string::npos);
  const std::string report = bench::format_report(*result_);
  EXPECT_NE(report.find("## Goal table"), std::string::npos);
  EXPECT_NE(report.find("### Embree's forms"), std::string::npos);
  for (const Json& scene : (*result_)["scenes"]) {
    const std::string name = scene["name"].get<std::string>();
    EXPECT_NE(report.find("| " + name + " "), std::string::npos) << name;
    EXPECT_NE(table.find("  " + name + " "), std::string::npos) << name;
  }
}

TEST(GoalProbe, MeasuresTheProbesWinnerAndRtcIntersect1) {
  if (!bench::embree_available()) GTEST_SKIP() << "built without Embree";
  bench::BenchConfig config = tiny_config();
  config.scenes = {"sphere:10"};
  config.goal.probe_rays = 512;  // a subset of the 1,073 rays
  config.goal.robust = false;
  const Json result = bench::run_bench(config);
  EXPECT_EQ(result["config"]["goal"]["embree_forms"], "probe");
  EXPECT_EQ(result["config"]["goal"]["probe_rays"], 512);
  const Json& goal = result["scenes"][0]["goal"];
  ASSERT_EQ(goal["cells"].size(), kKinds.size());  // the run's thread count only
  EXPECT_EQ(goal["embree_builds"].size(), 2u);
  for (const Json& cell : goal["cells"]) {
    SCOPED_TRACE(cell["kind"].get<std::string>());
    EXPECT_TRUE(cell["embree_robust"].is_null());
    EXPECT_TRUE(cell["robust_batch_ratio"].is_null());
    const Json& embree = cell["embree"];
    expect_agrees(embree["best"], false);
    expect_agrees(embree["single"], false);
    // Every form was probed; the probe's two fastest and the fastest
    // rtcIntersect1 were measured on the whole set, the best among them.
    std::vector<Json> probed(embree["forms"].begin(), embree["forms"].end());
    std::size_t native_forms = 0;
    for (const Json& build : goal["embree_builds"]) native_forms += 5 - build["lacks"].size();
    EXPECT_EQ(probed.size(), native_forms);
    std::stable_sort(probed.begin(), probed.end(), [](const Json& a, const Json& b) {
      return a["probe_mrays_per_s"].get<double>() > b["probe_mrays_per_s"].get<double>();
    });
    const Json& measured = embree["measured"];
    ASSERT_GE(measured.size(), 2u);
    ASSERT_LE(measured.size(), 3u);
    for (std::size_t m = 0; m < 2; ++m) {
      EXPECT_EQ(measured[m]["query"], probed[m]["query"]);
      EXPECT_EQ(measured[m]["device_config"], probed[m]["device_config"]);
    }
    double fastest = 0;
    bool single_measured = false;
    for (const Json& form : measured) {
      expect_agrees(form, false);
      fastest = std::max(fastest, form["mrays_per_s"].get<double>());
      single_measured |= form["query"] == "single";
    }
    EXPECT_TRUE(single_measured);
    EXPECT_DOUBLE_EQ(embree["best"]["mrays_per_s"].get<double>(), fastest);
  }
}

TEST(GoalOptions, RunsOnlyWhereAskedOrBothAreMeasured) {
  bench::BenchConfig config = tiny_config();
  config.scenes = {"sphere:4"};
  config.width = 8;
  config.height = 8;
  config.repeat = 1;
  config.accels = {"bvh-sah", "embree"};
  if (!bench::embree_available()) config.accels = {"bvh-sah"};
  EXPECT_FALSE(bench::run_bench(config)["scenes"][0].contains("goal"));
  EXPECT_TRUE(bench::run_bench(config)["config"]["goal"].is_null());
  config.accels = {"bvh8"};
  config.goal.enabled = true;
  if (!bench::embree_available()) {
    EXPECT_THROW(bench::run_bench(config), rtaccel::InvalidOptions);
    return;
  }
  config.goal.robust = false;
  config.embree_both_isas = false;
  EXPECT_TRUE(bench::run_bench(config)["scenes"][0].contains("goal"));
  config.goal.threads = {0};
  EXPECT_THROW(bench::run_bench(config), rtaccel::InvalidOptions);
  config.goal.threads = {};
  config.goal.accel = "octree";
  EXPECT_THROW(bench::run_bench(config), rtaccel::InvalidOptions);
}

}  // namespace
