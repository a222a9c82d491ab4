// rtaccel trace --mesh M | --scene S | --structure S.rtaccel --rays R.rays
// [--out H.hits]: build a structure (or a scene's two levels) once, or load
// a saved one, trace the rays --repeat times, print one JSON line of timings.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/ray_files.hpp"
#include "rtaccel/io/scene_file.hpp"
#include "rtaccel/io/structure_file.hpp"

namespace rtaccel::cli {
namespace {

struct TraceArgs {
  std::string mesh;
  std::string scene;
  std::string structure;
  std::string rays;
  std::string out;
  bool occluded = false;
  unsigned repeat = 3;
  BuildOptions build;
};

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

// The .hits records of an any-hit query (docs/file-formats.md): t = 0 and
// prim (geom, inst) = 0 where the ray is occluded, a miss record otherwise.
std::vector<Hit> occlusion_records(const std::vector<std::uint8_t>& occluded) {
  std::vector<Hit> hits(occluded.size());
  for (std::size_t i = 0; i < occluded.size(); ++i) {
    if (occluded[i] != 0) hits[i] = Hit{0.0f, 0u, 0.0f, 0.0f, 0u, 0u};
  }
  return hits;
}

// What is traced: a mesh's structure, or a scene.
struct Traced {
  std::function<void(std::span<const Ray>, std::span<Hit>)> intersect;
  std::function<void(std::span<const Ray>, std::span<std::uint8_t>)> occluded;
  std::function<void(std::span<Hit>)> to_file;  // closest hits into the .hits file's terms
  std::function<void(const std::filesystem::path&, std::span<const Hit>)> write;
  nlohmann::ordered_json facts;  // the JSON line's keys that describe it
};

int run_trace(const TraceArgs& args) {
  if (args.structure.empty()) require_mesh_or_scene(args.mesh, args.scene, "--mesh, --structure");
  // The rays first: a bad .rays file is reported before a large scene is built.
  const std::vector<Ray> rays = io::read_rays(args.rays);

  Traced traced;
  std::unique_ptr<Accelerator> accel;
  io::BuiltScene scene;
  double build_ms = 0;
  if (!args.structure.empty()) {
    const auto load_start = std::chrono::steady_clock::now();
    accel = io::read_structure_file(args.structure, args.build);
    traced.facts["load_ms"] = elapsed_ms(load_start);
    traced.intersect = [&](std::span<const Ray> r, std::span<Hit> h) { accel->intersect(r, h); };
    traced.occluded = [&](std::span<const Ray> r, std::span<std::uint8_t> o) { accel->occluded(r, o); };
    traced.to_file = [](std::span<Hit>) {};
    traced.write = [](const std::filesystem::path& file, std::span<const Hit> h) { io::write_hits(file, h); };
    traced.facts["structure"] = args.structure;
    traced.facts["triangles"] = accel->stats().triangles;
  } else if (args.scene.empty()) {
    const TriangleMesh mesh = gen::load_mesh(args.mesh);
    const auto build_start = std::chrono::steady_clock::now();
    accel = build_accelerator(mesh, args.build);
    build_ms = elapsed_ms(build_start);
    traced.intersect = [&](std::span<const Ray> r, std::span<Hit> h) { accel->intersect(r, h); };
    traced.occluded = [&](std::span<const Ray> r, std::span<std::uint8_t> o) { accel->occluded(r, o); };
    traced.to_file = [](std::span<Hit>) {};
    traced.write = [](const std::filesystem::path& file, std::span<const Hit> h) { io::write_hits(file, h); };
    traced.facts["mesh"] = args.mesh;
    traced.facts["triangles"] = mesh.triangle_count();
  } else {
    io::SceneDescription description = io::load_scene_file(args.scene);
    const std::size_t meshes = description.meshes.size();
    const auto build_start = std::chrono::steady_clock::now();
    scene = build_scene(std::move(description), args.build);
    build_ms = elapsed_ms(build_start);
    traced.intersect = [&](std::span<const Ray> r, std::span<Hit> h) { scene.scene->intersect(r, h); };
    traced.occluded = [&](std::span<const Ray> r, std::span<std::uint8_t> o) { scene.scene->occluded(r, o); };
    traced.to_file = [&](std::span<Hit> h) { scene.to_file_hits(h); };
    traced.write = [](const std::filesystem::path& file, std::span<const Hit> h) { io::write_scene_hits(file, h); };
    const SceneStats stats = scene.stats();
    traced.facts["scene"] = args.scene;
    traced.facts["meshes"] = meshes;
    traced.facts["instances"] = stats.instances;
    traced.facts["triangles"] = stats.triangles;
    traced.facts["instanced_triangles"] = stats.instanced_triangles;
  }

  std::vector<Hit> hits;
  std::vector<std::uint8_t> occluded;
  if (args.occluded) {
    occluded.resize(rays.size());
  } else {
    hits.resize(rays.size());
  }
  std::vector<double> trace_ms;
  for (unsigned i = 0; i < args.repeat; ++i) {
    const auto start = std::chrono::steady_clock::now();
    if (args.occluded) {
      traced.occluded(rays, occluded);
    } else {
      traced.intersect(rays, hits);
    }
    trace_ms.push_back(elapsed_ms(start));
  }

  if (args.occluded) {
    hits = occlusion_records(occluded);
  } else {
    traced.to_file(hits);
  }
  if (hits.size() != rays.size()) {
    throw std::runtime_error("internal error: " + std::to_string(hits.size()) + " results for " +
                             std::to_string(rays.size()) + " rays");
  }
  const auto hit_count = std::size_t(
      std::count_if(hits.begin(), hits.end(), [](const Hit& hit) { return hit.is_hit(); }));
  if (!args.out.empty()) traced.write(args.out, hits);

  const double median_ms = median(trace_ms);
  const double mrays_per_s = median_ms > 0.0 ? double(rays.size()) / (median_ms * 1e3) : 0.0;
  nlohmann::ordered_json line;
  line["accel"] = accel ? accel->stats().accel : args.build.accel;
  line.update(traced.facts);
  line["rays_file"] = args.rays;
  line["rays"] = rays.size();
  line["query"] = args.occluded ? "any" : "closest";
  line["threads"] = resolved_threads(args.build.threads);
  line["repeat"] = args.repeat;
  line["build_ms"] = build_ms;
  line["trace_ms_median"] = median_ms;
  line["trace_ms"] = trace_ms;
  line["mrays_per_s"] = mrays_per_s;
  line["hits"] = hit_count;
  if (!args.out.empty()) line["out"] = args.out;
  std::cout << line.dump() << '\n';
  return kExitOk;
}

}  // namespace

Command add_trace_command(CLI::App& root) {
  auto args = std::make_shared<TraceArgs>();
  CLI::App* app = root.add_subcommand(
      "trace", "Build a structure over a mesh (or a scene file's instances), or load a saved one, trace a .rays file, optionally "
               "write the .hits file, and print one JSON line of timings");
  CLI::Option* mesh = app->add_option("--mesh", args->mesh, "Mesh file or scene spec");
  CLI::Option* scene = add_scene_option(*app, args->scene, mesh);
  app->add_option("--structure", args->structure,
                  "A structure saved by `rtaccel build` (.rtaccel) to trace instead of building one; "
                  "--threads, --wide-isa and --triangle-test still apply")
      ->excludes(mesh)
      ->excludes(scene);
  app->add_option("--rays", args->rays, ".rays file to trace")->required();
  app->add_option("--out", args->out,
                  ".hits file to write (none when absent): version 1 for --mesh and --structure, version 2 (with the mesh and "
                  "instance of each hit) for --scene");
  app->add_flag("--occluded", args->occluded,
                "Any-hit query: a hit record (t = 0, prim = 0) for each occluded ray");
  app->add_option("--repeat", args->repeat, "Times to trace the rays (the median is reported)")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 100000u))
      ->capture_default_str();
  add_build_options(*app, args->build);
  return {app, [args] { return run_trace(*args); }};
}

}  // namespace rtaccel::cli
