#include "bench/forest_run.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <system_error>

#include "bench/clock.hpp"
#include "bench/embree_dynamic.hpp"
#include "bench/forest.hpp"
#include "bench/scene_tracer.hpp"
#include "bench/statistics.hpp"

namespace rtaccel::bench {
namespace {

// The procedural stand-ins where no real mesh is found: three sizes of sphere.
const std::vector<std::string> kProceduralForest = {"sphere:30", "sphere:40", "sphere:50"};

constexpr const char* kKinds[] = {"primary", "diffuse", "shadow"};

// One implementation's figures over the frames.
struct Side {
  const Accelerator* tracer = nullptr;
  std::vector<double> update_ms, top_level_ms;
  std::vector<double> mrays[3];  // per kind of kKinds
  std::vector<Hit> hits[2];      // this frame's primary and diffuse answers
  std::vector<std::uint8_t> blocked;
  Json per_frame;
};

void trace_kind(int kind, const std::vector<Ray>& rays, std::vector<Side*> sides, unsigned repeat) {
  std::vector<std::vector<double>> times(sides.size());
  for (Side* side : sides) {
    if (kind < 2) side->hits[kind].resize(rays.size());
    else side->blocked.resize(rays.size());
  }
  for (unsigned run = 0; run < std::max(1u, repeat); ++run) {
    for (std::size_t s = 0; s < sides.size(); ++s) {
      const auto start = Clock::now();
      if (kind < 2) sides[s]->tracer->intersect(rays, sides[s]->hits[kind]);
      else sides[s]->tracer->occluded(rays, sides[s]->blocked);
      times[s].push_back(ms_since(start));
    }
  }
  for (std::size_t s = 0; s < sides.size(); ++s) {
    const double ms = *std::min_element(times[s].begin(), times[s].end());  // the fastest, as motion_run
    const double mrays = ms > 0 ? double(rays.size()) / (ms * 1e3) : 0.0;
    sides[s]->mrays[kind].push_back(mrays);
    sides[s]->per_frame[kKinds[kind]] = {{"trace_ms", ms}, {"mrays_per_s", mrays}};
  }
}

// Hit versus miss, and a different surface (instance or triangle) at a
// different distance (the same t is a tie where either answer is right).
Json compare_hits(const std::vector<Hit>& ours, const std::vector<Hit>& theirs) {
  std::size_t hit_mismatches = 0, surface_mismatches = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    if (ours[i].is_hit() != theirs[i].is_hit()) {
      ++hit_mismatches;
    } else if (ours[i].is_hit() && (ours[i].inst != theirs[i].inst || ours[i].prim != theirs[i].prim)) {
      const float t0 = ours[i].t, t1 = theirs[i].t;
      if (std::fabs(t0 - t1) > 1e-5f * std::max(std::fabs(t0), std::fabs(t1))) ++surface_mismatches;
    }
  }
  return {{"rays", ours.size()}, {"hit_mismatches", hit_mismatches}, {"surface_mismatches", surface_mismatches}};
}

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (const double value : values) sum += value;
  return values.empty() ? 0.0 : sum / double(values.size());
}

Json summary(const Side& side) {
  Json json;
  json["mean_update_ms"] = mean(side.update_ms);
  if (!side.top_level_ms.empty()) json["mean_top_level_ms"] = mean(side.top_level_ms);
  for (int kind = 0; kind < 3; ++kind) json["mean_mrays_per_s"][kKinds[kind]] = mean(side.mrays[kind]);
  json["mrays_per_s_geomean"] =
      geometric_mean({mean(side.mrays[0]), mean(side.mrays[1]), mean(side.mrays[2])});
  return json;
}

}  // namespace

std::vector<std::string> forest_mesh_specs(const AnimationConfig& animation, const std::filesystem::path& mesh_dir) {
  if (!animation.forest_meshes.empty()) return animation.forest_meshes;
  std::vector<std::string> found;
  for (const std::string& name : kRealMeshes) {
    std::error_code error;
    const std::filesystem::path file = mesh_dir / name;
    if (std::filesystem::is_regular_file(file, error) && std::filesystem::file_size(file, error) > 0 && !error)
      found.push_back(file.string());
  }
  return found.empty() ? kProceduralForest : found;
}

Json run_forest(const std::vector<std::string>& mesh_specs, const BenchConfig& config, bool embree,
                const Progress& progress) {
  const AnimationConfig& animation = config.animation;
  progress.say("-", "load");
  const auto load_start = Clock::now();
  std::vector<TriangleMesh> meshes;
  for (const std::string& spec : mesh_specs) meshes.push_back(load_scene(spec));
  const double load_ms = ms_since(load_start);
  const Forest forest = make_forest(std::move(meshes), animation.forest_instances, config.seed);

  Json json;
  json["instances"] = forest.trees.size();
  json["frames"] = animation.forest_frames;
  json["ground_side"] = forest.side;
  json["load_ms"] = load_ms;
  std::size_t mesh_triangles = 0;
  for (std::size_t m = 0; m < forest.meshes.size(); ++m) {
    json["meshes"].push_back({{"spec", mesh_specs[m]},
                              {"name", scene_file_name(mesh_specs[m])},
                              {"triangles", forest.meshes[m].triangle_count()}});
    mesh_triangles += forest.meshes[m].triangle_count();
  }
  json["mesh_triangles"] = mesh_triangles;

  // rtaccel: one scene per mesh, instanced by the forest scene.
  progress.say("rtaccel", "build");
  SceneOptions options;
  options.build = config.build;
  options.build.accel = BuildOptions{}.accel;
  options.build.threads = config.threads;
  auto start = Clock::now();
  std::vector<std::shared_ptr<Scene>> mesh_scenes;
  std::size_t mesh_bytes = 0;
  for (const TriangleMesh& mesh : forest.meshes) {
    auto scene = std::make_shared<Scene>(options);
    scene->add_mesh(mesh);
    scene->commit();
    mesh_bytes += scene->stats().bytes;
    mesh_scenes.push_back(std::move(scene));
  }
  Scene world(options);
  world.add_mesh(forest.ground);
  for (std::size_t i = 0; i < forest.trees.size(); ++i) {
    world.add_instance(mesh_scenes[forest.trees[i].mesh], forest.transform(i, 0), 0xFFFFFFFFu, std::uint32_t(i));
  }
  world.commit();
  const double rtaccel_build_ms = ms_since(start);
  const SceneStats world_stats = world.stats();
  const SceneTracer world_tracer(world);

  std::unique_ptr<EmbreeInstances> embree_scene;
  double embree_build_ms = 0;
  if (embree) {
    progress.say("embree", "build");
    std::vector<EmbreePlacement> placements(forest.trees.size());
    for (std::size_t i = 0; i < placements.size(); ++i) placements[i] = {forest.trees[i].mesh, forest.transform(i, 0)};
    EmbreeOptions embree_options;
    embree_options.quality = config.embree_quality;
    embree_options.threads = config.threads;
    start = Clock::now();
    embree_scene = make_embree_instances(forest.meshes, placements, forest.ground, embree_options);
    embree_build_ms = ms_since(start);
  }

  Side ours, theirs;
  ours.tracer = &world_tracer;
  theirs.tracer = embree_scene.get();
  std::vector<Side*> sides{&ours};
  if (embree_scene) sides.push_back(&theirs);
  const std::vector<Ray> primary = forest_primary_rays(forest, animation.forest_width, animation.forest_height);
  std::vector<Transform3x4> transforms(forest.trees.size());
  Json per_frame = Json::array();
  for (unsigned frame = 1; frame <= animation.forest_frames; ++frame) {
    progress.say("-", "frame " + std::to_string(frame));
    for (std::size_t i = 0; i < transforms.size(); ++i) transforms[i] = forest.transform(i, frame);
    ours.per_frame = Json::object();
    theirs.per_frame = Json::object();
    start = Clock::now();
    for (std::size_t i = 0; i < transforms.size(); ++i) world.set_transform(GeometryId(i + 1), transforms[i]);
    world.commit();
    ours.update_ms.push_back(ms_since(start));
    ours.top_level_ms.push_back(world.stats().top_level_ms);
    ours.per_frame["update_ms"] = ours.update_ms.back();
    ours.per_frame["commit_ms"] = world.stats().commit_ms;
    ours.per_frame["top_level_ms"] = world.stats().top_level_ms;
    if (embree_scene) {
      start = Clock::now();
      embree_scene->set_transforms(transforms);
      theirs.update_ms.push_back(ms_since(start));
      theirs.per_frame["update_ms"] = theirs.update_ms.back();
    }

    trace_kind(0, primary, sides, animation.repeat);
    const std::vector<Ray> diffuse =
        forest_secondary_rays(forest, frame, primary, ours.hits[0], ForestBounce::diffuse, config.seed);
    const std::vector<Ray> shadow =
        forest_secondary_rays(forest, frame, primary, ours.hits[0], ForestBounce::shadow, config.seed);
    trace_kind(1, diffuse, sides, animation.repeat);
    trace_kind(2, shadow, sides, animation.repeat);

    Json record;
    record["frame"] = frame;
    record["rtaccel"] = ours.per_frame;
    std::size_t primary_hits = 0;
    for (const Hit& hit : ours.hits[0]) primary_hits += hit.is_hit() ? 1 : 0;
    record["primary_hit_fraction"] = primary.empty() ? 0.0 : double(primary_hits) / double(primary.size());
    if (embree_scene) {
      record["embree"] = theirs.per_frame;
      std::size_t blocked_mismatches = 0;
      for (std::size_t i = 0; i < shadow.size(); ++i) blocked_mismatches += ours.blocked[i] != theirs.blocked[i];
      record["agreement_with_embree"] = {{"primary", compare_hits(ours.hits[0], theirs.hits[0])},
                                         {"diffuse", compare_hits(ours.hits[1], theirs.hits[1])},
                                         {"shadow_mismatches", blocked_mismatches}};
    }
    per_frame.push_back(std::move(record));
  }

  json["instanced_triangles"] = world_stats.instanced_triangles;
  json["rays_per_kind"] = primary.size();
  json["repeat"] = std::max(1u, animation.repeat);
  Json rtaccel = summary(ours);
  rtaccel["accel"] = options.build.accel;
  rtaccel["build_ms"] = rtaccel_build_ms;
  rtaccel["top_level_nodes"] = world_stats.top_level_nodes;
  rtaccel["forest_bytes"] = world_stats.bytes;  // the top level, its entries and the ground
  rtaccel["mesh_bytes"] = mesh_bytes;           // the instanced meshes' structures, once each
  rtaccel["bytes"] = world_stats.bytes + mesh_bytes;
  json["rtaccel"] = std::move(rtaccel);
  if (embree_scene) {
    Json theirs_json = summary(theirs);
    theirs_json["build_quality"] = config.embree_quality;
    theirs_json["build_ms"] = embree_build_ms;
    theirs_json["device_bytes"] = embree_scene->device_bytes();
    json["embree"] = std::move(theirs_json);
  }
  json["per_frame"] = std::move(per_frame);
  return json;
}

}  // namespace rtaccel::bench
