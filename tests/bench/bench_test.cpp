// The bench on tiny scenes: bench.json has every key, the numbers are
// consistent with each other (hit counts against naive on the sampled rays,
// ratios, ray counts), the pictures and report.md are written; and the
// `rtaccel bench` / `rtaccel render` commands run end to end. Speed is never
// asserted.
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/embree_tracer.hpp"
#include "rtaccel/accelerator.hpp"
#include "rtaccel/render/render.hpp"

namespace {

namespace bench = rtaccel::bench;
using bench::Json;

std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("rtaccel_bench_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void expect_png(const std::filesystem::path& file, int width, int height) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(file.string().c_str(), &w, &h, &n, 3);
  ASSERT_NE(data, nullptr) << file << " is not a readable PNG";
  stbi_image_free(data);
  EXPECT_EQ(w, width) << file;
  EXPECT_EQ(h, height) << file;
}

const std::vector<std::string> kScenes = {"uniform:2000", "clustered:2000:7", "sphere:10"};
constexpr unsigned kWidth = 40, kHeight = 30;
constexpr std::size_t kSample = 200;

// One bench run shared by the tests below.
class QuickBench : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(temp_dir("quick"));
    bench::BenchConfig config;
    config.scenes = kScenes;
    config.width = kWidth;
    config.height = kHeight;
    config.repeat = 2;
    config.naive_sample = kSample;
    config.quick = true;
    config.out_dir = *dir_;
    returned_ = new Json(bench::run_bench(config));
    written_ = new Json(Json::parse(read_file(*dir_ / "bench.json")));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete returned_;
    delete written_;
  }
  static std::filesystem::path* dir_;
  static Json* returned_;
  static Json* written_;
};
std::filesystem::path* QuickBench::dir_ = nullptr;
Json* QuickBench::returned_ = nullptr;
Json* QuickBench::written_ = nullptr;

std::vector<std::string> expected_accels() {
  std::vector<std::string> names = rtaccel::accelerator_names();
  if (bench::embree_available()) names.push_back("embree");
  return names;
}

TEST_F(QuickBench, FileEqualsTheReturnedDocument) { EXPECT_EQ(*written_, *returned_); }

TEST_F(QuickBench, HasTheMachineAndConfig) {
  const Json& result = *written_;
  for (const char* key : {"tool", "timestamp", "machine", "config", "scenes", "wall_s"}) {
    EXPECT_TRUE(result.contains(key)) << key;
  }
  const Json& machine = result["machine"];
  for (const char* key : {"cpu_model", "logical_cpus", "physical_cores", "threads", "os", "compiler", "build_type",
                          "cxx_flags", "tbb_version", "embree_version"}) {
    EXPECT_TRUE(machine.contains(key)) << key;
  }
  EXPECT_FALSE(machine["cpu_model"].get<std::string>().empty());
  EXPECT_GE(machine["threads"].get<unsigned>(), 1u);
  EXPECT_NE(machine["compiler"].get<std::string>(), "unknown");
  const Json& config = result["config"];
  EXPECT_EQ(config["scenes"], Json(kScenes));
  EXPECT_EQ(config["accels"], Json(expected_accels()));
  EXPECT_EQ(config["ray_kinds"], Json({"primary", "diffuse", "shadow"}));
  EXPECT_EQ(config["rays_per_kind"].get<std::size_t>(), std::size_t(kWidth) * kHeight);
  EXPECT_EQ(config["threads"], machine["threads"]);
}

TEST_F(QuickBench, EveryAcceleratorHasEveryFigure) {
  const Json& result = *written_;
  ASSERT_EQ(result["scenes"].size(), kScenes.size());
  const std::size_t rays = std::size_t(kWidth) * kHeight;
  for (const Json& scene : result["scenes"]) {
    SCOPED_TRACE(scene["spec"].get<std::string>());
    for (const char* key : {"spec", "name", "triangles", "valid_triangles", "load_ms", "rays_per_kind", "sample_rays",
                            "results", "shaded_image", "heatmap_scale", "scene_ms"}) {
      EXPECT_TRUE(scene.contains(key)) << key;
    }
    EXPECT_EQ(scene["rays_per_kind"].get<std::size_t>(), rays);
    EXPECT_EQ(scene["sample_rays"].get<std::size_t>(), kSample);
    std::vector<std::string> names;
    for (const Json& entry : scene["results"]) names.push_back(entry["accel"].get<std::string>());
    EXPECT_EQ(names, expected_accels());

    for (const Json& entry : scene["results"]) {
      const std::string name = entry["accel"].get<std::string>();
      SCOPED_TRACE(name);
      const bool rtaccel_structure = entry["implementation"] == "rtaccel";
      EXPECT_EQ(entry["sampled"].get<bool>(), name == "naive");
      EXPECT_GE(entry["build_ms"].get<double>(), 0.0);
      EXPECT_EQ(entry["stats"]["triangles"], scene["triangles"]);
      EXPECT_EQ(entry["stats"]["valid_triangles"], scene["valid_triangles"]);
      if (rtaccel_structure) {
        for (const char* key : {"nodes", "leaves", "max_depth", "total_bytes", "bytes_per_triangle", "sah_cost"}) {
          EXPECT_TRUE(entry["stats"].contains(key)) << key;
        }
        EXPECT_GT(entry["stats"]["total_bytes"].get<double>(), 0.0);
      }
      if (name == "bvh-sah" || name == "bvh-median") {
        EXPECT_GT(entry["stats"]["nodes"].get<std::size_t>(), 1u);
        EXPECT_GT(entry["stats"]["sah_cost"].get<double>(), 0.0);
      }
      if (name == "grid") {
        EXPECT_TRUE(entry["stats"].contains("cells_per_axis"));
      }
      for (const char* kind : {"primary", "diffuse", "shadow"}) {
        SCOPED_TRACE(kind);
        const Json& k = entry["rays"][kind];
        const std::size_t traced = name == "naive" ? kSample : rays;
        EXPECT_EQ(k["rays"].get<std::size_t>(), traced);
        EXPECT_GE(k["runs"].get<unsigned>(), 1u);
        EXPECT_LE(k["runs"].get<unsigned>(), 2u);
        EXPECT_EQ(k["times_ms"].size(), k["runs"].get<std::size_t>());
        EXPECT_GT(k["mrays_per_s"].get<double>(), 0.0);
        EXPECT_LE(k["hits"].get<std::size_t>(), traced);
        EXPECT_LE(k["sample_hits"].get<std::size_t>(), kSample);
        EXPECT_EQ(k["query"], std::string(kind) == "shadow" ? "any" : "closest");
        EXPECT_TRUE(k["speedup_over_naive"].is_number());
        if (bench::embree_available()) {
          EXPECT_TRUE(k["relative_to_embree"].is_number());
        }
        const bool counted = rtaccel_structure && std::string(kind) != "shadow";
        EXPECT_EQ(k.contains("cost"), counted);
        if (counted) {
          // naive's count is confirmed on the first 64 sample rays only.
          EXPECT_EQ(k["cost"]["rays"].get<std::size_t>(), name == "naive" ? std::min<std::size_t>(64, kSample) : traced);
          EXPECT_GE(k["cost"]["mean_cost"].get<double>(), k["cost"]["mean_triangles_tested"].get<double>());
          EXPECT_LE(k["cost"]["p99_cost"].get<double>(), k["cost"]["max_cost"].get<double>());
        }
      }
      if (name == "naive") {
        // naive tests every valid triangle on every ray.
        EXPECT_DOUBLE_EQ(entry["rays"]["primary"]["cost"]["mean_triangles_tested"].get<double>(),
                         scene["valid_triangles"].get<double>());
        EXPECT_DOUBLE_EQ(entry["speedup_over_naive"].get<double>(), 1.0);
      }
      if (name == "embree") {
        EXPECT_DOUBLE_EQ(entry["relative_to_embree"].get<double>(), 1.0);
        EXPECT_TRUE(entry.contains("device_configs_tried"));
      }
    }
  }
}

TEST_F(QuickBench, HitCountsAgreeWithNaiveOnTheSampledRays) {
  for (const Json& scene : written_->at("scenes")) {
    SCOPED_TRACE(scene["spec"].get<std::string>());
    const Json* naive = nullptr;
    for (const Json& entry : scene["results"]) {
      if (entry["accel"] == "naive") naive = &entry;
    }
    ASSERT_NE(naive, nullptr);
    std::set<std::size_t> primary_hit_counts;  // over the full sets, rtaccel structures only
    for (const Json& entry : scene["results"]) {
      SCOPED_TRACE(entry["accel"].get<std::string>());
      for (const char* kind : {"primary", "diffuse", "shadow"}) {
        SCOPED_TRACE(kind);
        const Json& k = entry["rays"][kind];
        const std::size_t reference = (*naive)["rays"][kind]["sample_hits"].get<std::size_t>();
        EXPECT_EQ((*naive)["rays"][kind]["hits"].get<std::size_t>(), reference);
        if (entry["implementation"] == "rtaccel") {
          EXPECT_EQ(k["sample_hits"].get<std::size_t>(), reference);
          EXPECT_EQ(k["sample_hit_mismatches"].get<std::size_t>(), 0u);
          EXPECT_EQ(k["sample_prim_mismatches"].get<std::size_t>(), 0u);
        } else {
          // Embree's watertight test may differ on a ray through an edge.
          const auto off = std::llabs(k["sample_hits"].get<long long>() - (long long)reference);
          EXPECT_LE(off, 2);
        }
      }
      if (entry["accel"] != "naive" && entry["implementation"] == "rtaccel") {
        primary_hit_counts.insert(entry["rays"]["primary"]["hits"].get<std::size_t>());
      }
    }
    EXPECT_EQ(primary_hit_counts.size(), 1u) << "the structures disagree on the full primary set";
  }
}

TEST_F(QuickBench, PicturesAndReportAreWritten) {
  const std::string report = read_file(*dir_ / "report.md");
  ASSERT_FALSE(report.empty());
  const int legend = int(rtaccel::render::heatmap_legend_height(kWidth));
  for (const Json& scene : written_->at("scenes")) {
    SCOPED_TRACE(scene["spec"].get<std::string>());
    EXPECT_NE(report.find("## " + scene["spec"].get<std::string>()), std::string::npos);
    const std::string shaded = scene["shaded_image"].get<std::string>();
    expect_png(*dir_ / shaded, kWidth, kHeight);
    EXPECT_NE(report.find("(" + shaded + ")"), std::string::npos);
    EXPECT_GT(scene["heatmap_scale"]["max_cost"].get<double>(), 0.0);
    std::size_t heatmaps = 0;
    for (const Json& entry : scene["results"]) {
      const bool wanted = entry["implementation"] == "rtaccel" && entry["accel"] != "naive";
      EXPECT_EQ(entry.contains("heatmap_image"), wanted) << entry["accel"];
      if (!wanted) continue;
      ++heatmaps;
      const std::string file = entry["heatmap_image"].get<std::string>();
      expect_png(*dir_ / file, kWidth, kHeight + legend);
      EXPECT_NE(report.find("(" + file + ")"), std::string::npos) << file;
    }
    EXPECT_EQ(heatmaps, rtaccel::accelerator_names().size() - 1);
  }
}

TEST_F(QuickBench, TableNamesEverySceneAndAccelerator) {
  const std::string table = bench::format_table(*written_);
  for (const std::string& scene : kScenes) EXPECT_NE(table.find(scene), std::string::npos) << scene;
  for (const std::string& accel : expected_accels()) EXPECT_NE(table.find(accel), std::string::npos) << accel;
  EXPECT_NE(table.find("naive*"), std::string::npos);
}

TEST(Bench, RejectsUnknownAcceleratorsAndBadOptions) {
  bench::BenchConfig config;
  config.scenes = {"uniform:100"};
  config.write_files = false;
  config.accels = {"bvh-sah", "octree"};
  EXPECT_THROW(bench::run_bench(config), rtaccel::InvalidOptions);
  config.accels = {"bvh-sah"};
  config.repeat = 0;
  EXPECT_THROW(bench::run_bench(config), rtaccel::InvalidOptions);
  config.repeat = 1;
  config.scenes = {"uniform:x"};
  EXPECT_THROW(bench::run_bench(config), std::invalid_argument);
}

TEST(Bench, SelectedAcceleratorsAndRayKindsOnly) {
  bench::BenchConfig config;
  config.scenes = {"uniform:500"};
  config.accels = {"grid", "bvh-median"};
  config.ray_kinds = {rtaccel::gen::RayKind::shadow, rtaccel::gen::RayKind::random};
  config.width = 16;
  config.height = 8;
  config.repeat = 1;
  config.write_files = false;
  const Json result = bench::run_bench(config);
  const Json& results = result["scenes"][0]["results"];
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0]["accel"], "bvh-median");  // in registration order
  EXPECT_EQ(results[1]["accel"], "grid");
  EXPECT_TRUE(results[0]["rays"].contains("random"));
  EXPECT_FALSE(results[0]["rays"].contains("primary"));
  EXPECT_TRUE(results[0]["rays"]["shadow"]["speedup_over_naive"].is_null());
  EXPECT_TRUE(results[0]["rays"]["random"]["cost"].is_object());
}

TEST(Bench, RepeatedScenesGetTheirOwnPictures) {
  const std::filesystem::path dir = temp_dir("repeated");
  bench::BenchConfig config;
  config.scenes = {"uniform:300", "uniform:300"};
  config.accels = {"bvh-sah"};
  config.width = 8;
  config.height = 8;
  config.repeat = 1;
  config.out_dir = dir;
  const Json result = bench::run_bench(config);
  EXPECT_EQ(result["scenes"][0]["name"], "uniform-300");
  EXPECT_EQ(result["scenes"][1]["name"], "uniform-300-2");
  EXPECT_TRUE(std::filesystem::exists(dir / "images" / "uniform-300-2-bvh-sah-heatmap.png"));
  std::filesystem::remove_all(dir);
}

TEST(Bench, DefaultScenes) {
  const std::filesystem::path empty = temp_dir("no_meshes");
  EXPECT_EQ(bench::default_scenes(true, empty), (std::vector<std::string>{"uniform:50000", "clustered:50000", "sphere:50"}));
  EXPECT_EQ(bench::default_scenes(false, empty),
            (std::vector<std::string>{"uniform:1000000", "clustered:1000000", "sphere"}));
  std::ofstream(empty / "armadillo.off") << "OFF\n";
  std::ofstream(empty / "refined_elephant.off") << "OFF\n";
  const std::vector<std::string> quick = bench::default_scenes(true, empty);
  ASSERT_EQ(quick.size(), 3u);
  EXPECT_EQ(std::filesystem::path(quick[2]).filename(), "armadillo.off");
  const std::vector<std::string> full = bench::default_scenes(false, empty);
  ASSERT_EQ(full.size(), 4u);
  EXPECT_EQ(std::filesystem::path(full[3]).filename(), "refined_elephant.off");
  std::filesystem::remove_all(empty);

  EXPECT_EQ(bench::scene_file_name("uniform:1000"), "uniform-1000");
  EXPECT_EQ(bench::scene_file_name("cache/meshes/bunny00.off"), "bunny00");
  EXPECT_EQ(bench::scene_file_name("sphere"), "sphere");
  EXPECT_EQ(bench::load_scene("sphere:2").triangle_count(), 80u);
}

// ---- the commands ---------------------------------------------------------

int run(const std::string& command) { return std::system(command.c_str()); }

TEST(Commands, BenchQuickWritesItsFiles) {
  const std::filesystem::path dir = temp_dir("cli_bench");
  const std::string command = std::string("cd ") + dir.string() + " && CI=1 " + RTACCEL_CLI_PATH +
                              " bench --quick --scenes uniform:3000,sphere:8 --width 24 --height 16 --out res"
                              " >stdout.txt 2>stderr.txt";
  ASSERT_EQ(run(command), 0) << read_file(dir / "stderr.txt");
  EXPECT_EQ(read_file(dir / "stderr.txt"), "") << "no progress lines in CI";
  const std::string out = read_file(dir / "stdout.txt");
  EXPECT_NE(out.find("uniform:3000"), std::string::npos) << out;
  EXPECT_NE(out.find("bvh-sah"), std::string::npos) << out;
  const Json result = Json::parse(read_file(dir / "res" / "bench.json"));
  EXPECT_EQ(result["config"]["width"], 24);
  EXPECT_EQ(result["config"]["repeat"], 1);  // --quick
  EXPECT_EQ(result["scenes"].size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(dir / "res" / "report.md"));
  std::filesystem::remove_all(dir);
}

TEST(Commands, BenchRejectsUnknownAccelerator) {
  const std::filesystem::path dir = temp_dir("cli_bad");
  const std::string command = std::string("cd ") + dir.string() + " && " + RTACCEL_CLI_PATH +
                              " bench --accels octree --scenes uniform:10 >stdout.txt 2>stderr.txt";
  const int status = run(command);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(read_file(dir / "stderr.txt").find("octree"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Commands, RenderEveryMode) {
  const std::filesystem::path dir = temp_dir("cli_render");
  for (const char* mode : {"shaded", "heatmap", "depth"}) {
    SCOPED_TRACE(mode);
    const std::filesystem::path png = dir / (std::string(mode) + ".png");
    const std::string command = std::string(RTACCEL_CLI_PATH) + " render --mesh sphere:8 --accel grid --mode " + mode +
                                " --out " + png.string() + " --width 40 --height 30 >/dev/null";
    ASSERT_EQ(run(command), 0);
    const int legend = std::string(mode) == "heatmap" ? int(rtaccel::render::heatmap_legend_height(40)) : 0;
    expect_png(png, 40, 30 + legend);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
