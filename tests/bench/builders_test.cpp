// The builders section on a tiny scene: every contender built on each
// thread count and traced, its bytes and ratios consistent with what the
// library reports on its own, its answers those of the default build.
// Speed is never asserted.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/builder_run.hpp"
#include "bench/embree_tracer.hpp"
#include "rtaccel/accelerator.hpp"

namespace {

namespace bench = rtaccel::bench;
using bench::Json;

TEST(Builders, EveryContenderOnEveryThreadCount) {
  bench::BenchConfig config;
  config.scenes = {"clustered:3000:4"};
  config.accels = {"bvh8"};
  config.width = 33;
  config.height = 21;
  config.repeat = 1;
  config.threads = 2;
  config.write_files = false;
  config.animation.enabled = false;
  config.goal.enabled = false;
  config.builders.enabled = true;
  config.builders.threads = {1, 2};
  config.builders.repeat = 2;
  const Json result = bench::run_bench(config);
  ASSERT_TRUE(result.contains("builders"));
  ASSERT_EQ(result["builders"].size(), 1u);
  const Json& entry = result["builders"][0];
  EXPECT_EQ(entry["rays"].get<std::size_t>(), std::size_t(33 * 21));
  std::vector<std::string> names;
  for (const Json& row : entry["contenders"]) names.push_back(row["name"].get<std::string>());
  std::vector<std::string> expected = {"bvh8 sah", "bvh8 morton", "bvh8-compact sah"};
  if (bench::embree_available()) expected.insert(expected.end(), {"embree low", "embree medium", "embree high"});
  EXPECT_EQ(names, expected);

  const rtaccel::TriangleMesh mesh = bench::load_scene("clustered:3000:4");
  const Json* medium = nullptr;
  for (const Json& row : entry["contenders"])
    if (row["name"] == "embree medium") medium = &row;
  for (const Json& row : entry["contenders"]) {
    const std::string name = row["name"].get<std::string>();
    for (const char* threads : {"1", "2"}) {
      EXPECT_GT(row["build_ms"][threads].get<double>(), 0.0) << name;
      if (medium) {
        EXPECT_DOUBLE_EQ(row["build_x_embree_medium"][threads].get<double>(),
                         row["build_ms"][threads].get<double>() / (*medium)["build_ms"][threads].get<double>())
            << name;
      } else {
        EXPECT_TRUE(row["build_x_embree_medium"][threads].is_null()) << name;
      }
    }
    EXPECT_GT(row["trace_ns_per_ray"].get<double>(), 0.0) << name;
    EXPECT_GT(row["bytes_per_triangle"].get<double>(), 0.0) << name;
    // rtaccel's own trees answer exactly alike.
    if (name.rfind("bvh8", 0) == 0) {
      EXPECT_EQ(row["answers_differing_from_first"].get<std::size_t>(), 0u) << name;
      rtaccel::BuildOptions options;
      options.wide_builder = name == "bvh8 morton" ? "morton" : "sah";
      const rtaccel::AccelStats stats =
          name == "bvh8-compact sah"
              ? rtaccel::make_compact_accelerator(std::make_shared<const rtaccel::TriangleMesh>(mesh), options)->stats()
              : rtaccel::make_accelerator(mesh, options)->stats();
      const double bytes = double(stats.total_bytes());
      EXPECT_DOUBLE_EQ(row["bytes_per_triangle"].get<double>(), bytes / double(mesh.triangle_count())) << name;
    }
  }
  // The chart gives every contender a point of its own colour.
  const bench::LineChart chart = bench::pareto_chart(entry);
  ASSERT_EQ(chart.series.size(), names.size());
  for (std::size_t a = 0; a < chart.series.size(); ++a) {
    EXPECT_EQ(chart.series[a].name, names[a]);
    for (std::size_t b = 0; b < a; ++b) {
      const rtaccel::render::Rgb8 x = chart.series[a].colour, y = chart.series[b].colour;
      EXPECT_FALSE(x.r == y.r && x.g == y.g && x.b == y.b) << names[a] << " and " << names[b] << " share a colour";
    }
  }
  const std::string text = bench::format_table(result);
  EXPECT_NE(text.find("builders, trace on 2 threads"), std::string::npos);
  EXPECT_NE(bench::format_report(result).find("## Builders"), std::string::npos);
}

TEST(Builders, NoThreadCountsIsAnError) {
  bench::BenchConfig config;
  config.builders.threads = {};
  EXPECT_THROW(bench::run_builders("x", bench::load_scene("uniform:100"), config, 1, {}), rtaccel::InvalidOptions);
}

}  // namespace
