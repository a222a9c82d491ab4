// Per scene: build bvh-sah once to generate the ray sets (primary, diffuse,
// shadow: the same rays for everyone); then per accelerator: build (timed,
// wall clock), trace each ray set `repeat` times (median), count per-ray work
// with intersect_counting once (untimed), and keep the primary costs for the
// heat maps; finally Embree on the same rays. naive traces an evenly spaced
// sample of each ray set, which is also the set of rays on which every other
// structure's answers are checked against it. Last, the goal table
// (goal_run.hpp), which traces the goal structure built here once more.
#include "bench/scene_run.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <span>

#include "bench/agreement.hpp"
#include "bench/clock.hpp"
#include "bench/embree_run.hpp"
#include "bench/goal_run.hpp"
#include "bench/json_fields.hpp"
#include "bench/pictures.hpp"
#include "bench/ratios.hpp"
#include "bench/ray_sets.hpp"
#include "bench/timing_loop.hpp"

namespace rtaccel::bench {
namespace {

// Rays on which naive's counting traversal runs (it tests every triangle).
constexpr std::size_t kNaiveCountedRays = 64;

using HeatCosts = std::map<std::string, std::vector<RayCost>>;

// One built rtaccel structure on the scene's rays: its results entry. naive's
// answers become the reference; everyone else's are checked against it. The
// primary rays' costs go into heat_costs for the pictures (not naive's: it
// traces only the sample).
Json measure_structure(const std::string& name, const Accelerator& accel, double build_ms, const SceneRays& rays,
                       ReferenceAnswers& reference, HeatCosts& heat_costs, const RunContext& context) {
  const bool sampled = name == "naive";
  Json entry;
  entry["accel"] = name;
  entry["implementation"] = "rtaccel";
  entry["sampled"] = sampled;
  entry["build_ms"] = build_ms;
  entry["stats"] = stats_json(accel.stats());

  for (const RaySet& set : rays.sets) {
    const char* kind = gen::to_string(set.kind);
    context.progress.say(name, std::string("trace ") + kind);
    SampleAnswers answers;
    Json kind_json = trace_set(accel, set, sampled, context.config, rays.sample_index, answers);
    if (sampled) {
      compare_with_reference(kind_json, answers, &answers);
      reference[set.kind] = std::move(answers);
    } else {
      compare_with_reference(kind_json, answers, find_reference(reference, set.kind));
    }
    entry["rays"][kind] = kind_json;
  }

  // Per-ray work, once and untimed (closest-hit kinds only: the counting
  // variant is a closest-hit traversal, which would overstate any-hit work).
  bool counted_primary = false;
  for (const RaySet& set : rays.sets) {
    if (!is_closest_hit(set.kind)) continue;
    const char* kind = gen::to_string(set.kind);
    context.progress.say(name, std::string("count ") + kind);
    // naive's count is known in advance (every valid triangle on every
    // ray): it is confirmed on the first few sample rays only.
    const std::span<const Ray> counted =
        sampled ? std::span<const Ray>(set.sample).first(std::min(set.sample.size(), kNaiveCountedRays))
                : std::span<const Ray>(set.rays);
    std::vector<Hit> hits(counted.size());
    std::vector<RayCost> costs(counted.size());
    accel.intersect_counting(counted, hits, costs);
    entry["rays"][kind]["cost"] = cost_json(costs);
    if (set.kind == gen::RayKind::primary && !sampled) {
      heat_costs[name] = std::move(costs);
      counted_primary = true;
    }
  }
  if (!sampled && !counted_primary && !context.images_dir.empty()) {
    context.progress.say(name, "count primary (picture)");
    std::vector<Hit> hits(rays.primary.size());
    std::vector<RayCost> costs(rays.primary.size());
    accel.intersect_counting(rays.primary, hits, costs);
    heat_costs[name] = std::move(costs);
  }
  return entry;
}

}  // namespace

Json run_scene(const LoadedScene& loaded, const RunContext& context) {
  const BenchConfig& config = context.config;
  const auto scene_start = Clock::now();
  const TriangleMesh& mesh = loaded.mesh;
  Json scene;
  scene["spec"] = loaded.spec;
  scene["name"] = loaded.name;
  scene["load_ms"] = loaded.load_ms;
  const MeshValidation validation = mesh.validate();
  scene["triangles"] = mesh.triangle_count();
  scene["valid_triangles"] = validation.valid;
  scene["vertices"] = mesh.positions.size();
  const Aabb box = mesh.bounds();
  if (!box.is_empty()) {
    scene["bounds"] = {{"min", {box.min.x, box.min.y, box.min.z}}, {"max", {box.max.x, box.max.y, box.max.z}}};
  }

  BuildOptions build = config.build;
  build.threads = config.threads;

  // The ray sets, generated once (the same rays for everyone).
  const std::string generator_name = ray_generator_name();
  context.progress.say(generator_name, "build");
  build.accel = generator_name;
  auto start = Clock::now();
  std::unique_ptr<Accelerator> generator = make_accelerator(mesh, build);
  const double generator_build_ms = ms_since(start);

  context.progress.say(generator_name, "generate rays");
  const SceneRays rays = generate_scene_rays(mesh, *generator, config, validation.valid);
  scene["rays_per_kind"] = rays.primary.size();
  scene["sample_rays"] = rays.sample_index.size();
  const bool reuse_generator =
      std::find(context.accels.begin(), context.accels.end(), generator_name) != context.accels.end();
  if (!reuse_generator) generator.reset();

  ReferenceAnswers reference;
  HeatCosts heat_costs;
  std::unique_ptr<Accelerator> goal_accel;  // kept for the goal table
  Json results = Json::array();
  for (const std::string& name : context.accels) {
    std::unique_ptr<Accelerator> accel;
    double build_ms = 0;
    if (name == generator_name && generator) {
      accel = std::move(generator);
      build_ms = generator_build_ms;
    } else {
      context.progress.say(name, "build");
      build.accel = name;
      start = Clock::now();
      accel = make_accelerator(mesh, build);
      build_ms = ms_since(start);
    }
    results.push_back(measure_structure(name, *accel, build_ms, rays, reference, heat_costs, context));
    if (context.goal && name == config.goal.accel) goal_accel = std::move(accel);
  }
  generator.reset();

  if (context.embree) {
    Json entry = run_embree(mesh, rays.sets, rays.sample_index, reference, config, context.progress);
    if (!entry.is_null()) results.push_back(std::move(entry));
  }
  add_ratios(results, rays.sets);
  if (context.goal) scene["goal"] = run_goal(mesh, rays, reference, goal_accel.get(), context);
  goal_accel.reset();

  if (!context.images_dir.empty()) {
    context.progress.say("-", "pictures");
    write_scene_pictures(mesh, rays, heat_costs, config, context.images_dir, scene, results);
  }
  scene["results"] = std::move(results);
  scene["scene_ms"] = ms_since(scene_start);
  return scene;
}

}  // namespace rtaccel::bench
