// rtaccel bench: every structure (and Embree 3, where built) on the same
// scenes and rays; prints the tables and writes bench.json, report.md and the
// pictures into --out (see docs/bench.md).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "commands.hpp"

namespace rtaccel::cli {
namespace {

struct BenchArgs {
  bench::BenchConfig config;
  std::vector<std::string> rays = {"primary", "diffuse", "shadow"};
  std::string out = "out";
  std::string mesh_dir;
  bool quick = false;
  bool no_embree_avx2 = false;
  bool animation = false;
  bool no_animation = false;
  bool goal = false;
  bool no_goal = false;
  std::string embree_forms = "probe";
  CLI::App* app = nullptr;
};

// Quick: small scenes, 128x128 rays, one run per kind, unless given explicitly.
constexpr unsigned kQuickSide = 128;
constexpr unsigned kQuickRepeat = 1;

int run_bench_command(BenchArgs& args) {
  bench::BenchConfig config = args.config;
  config.quick = args.quick;
  if (args.quick) {
    if (args.app->count("--width") == 0) config.width = kQuickSide;
    if (args.app->count("--height") == 0) config.height = kQuickSide;
    if (args.app->count("--repeat") == 0) config.repeat = kQuickRepeat;
    bench::AnimationConfig quick = bench::quick_animation_config();
    if (args.app->count("--frames") != 0) quick.frames = config.animation.frames;
    if (args.app->count("--forest-instances") != 0) quick.forest_instances = config.animation.forest_instances;
    config.animation = quick;
  }
  if (args.animation) config.animation.enabled = true;
  if (args.no_animation) config.animation.enabled = false;
  if (args.goal) config.goal.enabled = true;
  if (args.no_goal) config.goal.enabled = false;
  config.goal.forms = args.embree_forms == "all" ? bench::GoalConfig::Forms::all : bench::GoalConfig::Forms::probe;
  config.ray_kinds.clear();
  for (const std::string& kind : args.rays) config.ray_kinds.push_back(gen::parse_ray_kind(kind));
  config.threads = config.build.threads;
  config.out_dir = args.out;
  config.mesh_dir = args.mesh_dir;
  config.embree_both_isas = !args.no_embree_avx2;
  if (bench::progress_wanted()) config.progress = &std::cerr;

  const bench::Json result = bench::run_bench(config);
  std::cout << bench::format_table(result);
  std::cout << "wrote " << (config.out_dir / "bench.json").string() << ", " << (config.out_dir / "report.md").string()
            << ", " << (config.out_dir / "report.html").string() << " and the pictures in "
            << (config.out_dir / "images").string() << '\n';
  return kExitOk;
}

}  // namespace

Command add_bench_command(CLI::App& root) {
  auto args = std::make_shared<BenchArgs>();
  bench::BenchConfig& config = args->config;
  CLI::App* app = root.add_subcommand(
      "bench", "Build every acceleration structure (and Embree 3, where built) on the same scenes, trace the "
               "same primary, diffuse and shadow rays, and report build time, memory, throughput and work per "
               "ray: tables on stdout, bench.json, report.md and heat maps in --out");
  args->app = app;
  app->add_option("--scenes", config.scenes,
                  "Comma-separated scene specs or mesh files (uniform:N, clustered:N, sphere[:SUBDIVISIONS], "
                  "FILE); default uniform:1000000, clustered:1000000 and the real meshes of --mesh-dir, or "
                  "the procedural sphere (1,003,520 triangles) when there are none")
      ->delimiter(',');
  app->add_option("--accels", config.accels,
                  "Comma-separated accelerators (see `rtaccel accels`, plus embree); default all")
      ->delimiter(',');
  app->add_option("--rays", args->rays, "Comma-separated ray kinds to time (primary, diffuse, shadow, random)")
      ->delimiter(',')
      ->check(CLI::IsMember({"primary", "diffuse", "shadow", "random"}))
      ->capture_default_str();
  app->add_option("--width", config.width, "Rays per kind: width x height (also the pictures' size)")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 4096u))
      ->capture_default_str();
  app->add_option("--height", config.height, "See --width")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 4096u))
      ->capture_default_str();
  app->add_option("--repeat", config.repeat, "Timed runs per ray kind (the median is reported)")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app->add_option("--max-seconds", config.max_seconds_per_kind,
                  "Fewer runs than --repeat when the next would take a ray kind past this many seconds")
      ->check(finite_validator())
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app->add_option("--naive-sample", config.naive_sample,
                  "Rays of each set that naive traces (evenly spaced); every structure is checked against "
                  "naive on them")
      ->check(decimal_validator())
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 24))
      ->capture_default_str();
  app->add_option("--naive-max-tests", config.naive_max_tests,
                  "Fewer naive rays (at least 64) where the sample would need more triangle tests per ray set; "
                  "0: no limit")
      ->check(finite_validator())
      ->check(CLI::Range(0.0, 1e15))
      ->capture_default_str();
  app->add_option("--seed", config.seed, "Seed of the diffuse and shadow rays")
      ->check(decimal_validator())
      ->capture_default_str();
  app->add_option("--out", args->out, "Folder for bench.json, report.md and images/")->capture_default_str();
  app->add_option("--mesh-dir", args->mesh_dir,
                  "Folder of the real meshes (bunny00.off, armadillo.off, refined_elephant.off); default "
                  "$RTACCEL_MESH_DIR or ./cache/meshes");
  app->add_flag("--quick", args->quick,
                "A short run (under 30 s on 2 cores): scenes of about 50,000 triangles, 128x128 rays, one run "
                "per kind, and a small animation section");
  app->add_option("--embree-quality", config.embree_quality, "Embree build quality")
      ->check(CLI::IsMember({"low", "medium", "high"}))
      ->capture_default_str();
  app->add_flag("--no-embree-avx2", args->no_embree_avx2,
                "Measure Embree with its default device only (not also with isa=avx2)");
  app->add_flag("--animation", args->animation,
                "Also run the animation section (a deforming mesh refitted or rebuilt per frame, a forest of "
                "moving instances) with chosen --scenes or --accels; it runs by default when neither is given");
  app->add_flag("--no-animation", args->no_animation, "Skip the animation section")->excludes("--animation");
  app->add_option("--frames", config.animation.frames, "Animation: frames of each motion")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 100000u))
      ->capture_default_str();
  app->add_option("--forest-instances", config.animation.forest_instances,
                  "Animation: instances in the forest (0: no forest)")
      ->check(decimal_validator())
      ->check(CLI::Range(std::size_t{0}, std::size_t{10000000}))
      ->capture_default_str();
  app->add_flag("--goal", args->goal,
                "Also run the goal table (bvh8 against Embree at its best) with chosen --accels; it runs by default "
                "wherever bvh8 and embree are both measured");
  app->add_flag("--no-goal", args->no_goal, "Skip the goal table")->excludes("--goal");
  app->add_flag("--builders", config.builders.enabled,
                "Also run the builders section: bvh8's builders (sah, morton) and Embree's low, medium and high "
                "builds, each on --builders-threads, with bytes per triangle, diffuse ns/ray and a Pareto chart");
  app->add_option("--builders-threads", config.builders.threads,
                  "Builders section: comma-separated build thread counts")
      ->delimiter(',')
      ->check(CLI::Range(1u, 1024u))
      ->capture_default_str();
  app->add_option("--goal-threads", config.goal.threads,
                  "Goal table: comma-separated thread counts of its cells (e.g. 1,2); default the run's --threads")
      ->delimiter(',')
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 1024u));
  app->add_option("--embree-forms", args->embree_forms,
                  "Goal table: how Embree's best query form is found per cell: probe (a short probe of every form "
                  "and ISA on a subset of the rays, then its two fastest and rtcIntersect1 on the whole set) or all "
                  "(every form and ISA on the whole set)")
      ->check(CLI::IsMember({"probe", "all"}))
      ->capture_default_str();
  app->add_option("--goal-repeat", config.goal.repeat,
                  "Goal table: interleaved runs of every contender on the whole set (the median is reported)")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app->add_option("--goal-probe-rays", config.goal.probe_rays, "Goal table: rays of each set the probe traces")
      ->check(decimal_validator())
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 24))
      ->capture_default_str();
  add_build_options(*app, config.build, false);
  return {app, [args] { return run_bench_command(*args); }};
}

}  // namespace rtaccel::cli
