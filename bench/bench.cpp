// rtaccel bench: the measurement loop (see bench.hpp and docs/bench.md).
//
// Per scene: load the mesh; build bvh-sah once to generate the ray sets
// (primary, diffuse, shadow: the same rays for everyone); then per
// accelerator: build (timed, wall clock), trace each ray set `repeat` times
// (median), count per-ray work with intersect_counting once (untimed), and
// keep the primary costs for the heat maps; finally Embree on the same rays.
// naive traces an evenly spaced sample of each ray set, which is also the
// set of rays on which every other structure's answers are checked against it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench.hpp"
#include "bench/bench_internal.hpp"
#include "bench/embree_tracer.hpp"
#include "rtaccel/io/io_error.hpp"
#include "rtaccel/render/image.hpp"
#include "rtaccel/render/render.hpp"

namespace rtaccel::bench {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

unsigned resolved_threads(unsigned requested) {
  if (requested != 0) return requested;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : hardware;
}

// The smallest naive sample naive_max_tests may cut it to.
constexpr std::size_t kMinNaiveSample = 64;

// Rays on which naive's counting traversal runs (it tests every triangle).
constexpr std::size_t kNaiveCountedRays = 64;

bool is_closest_hit(gen::RayKind kind) { return kind != gen::RayKind::shadow; }

class Progress {
 public:
  explicit Progress(std::ostream* out) : out_(out) {}
  void scene(std::size_t index, std::size_t count, const std::string& spec) {
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "[" + std::to_string(...).
    prefix_.assign(1, '[');
    prefix_.append(std::to_string(index + 1)).append(1, '/').append(std::to_string(count)).append("] ").append(spec);
  }
  void say(const std::string& accel, const std::string& phase) const {
    if (out_ != nullptr) *out_ << "bench: " << prefix_ << " | " << accel << " | " << phase << std::endl;
  }

 private:
  std::ostream* out_;
  std::string prefix_;
};

struct RaySet {
  gen::RayKind kind = gen::RayKind::primary;
  std::vector<Ray> rays;    // the full set
  std::vector<Ray> sample;  // rays[sample_index[j]]
};

// One structure's answers on the sample rays of one set.
struct SampleAnswers {
  std::vector<std::uint8_t> hit;
  std::vector<std::uint32_t> prim;
  std::vector<float> t;
};

// Evenly spaced indices: j * count / n for j < n = min(wanted, count).
std::vector<std::size_t> sample_indices(std::size_t count, std::size_t wanted) {
  const std::size_t n = std::min(count, wanted);
  std::vector<std::size_t> indices(n);
  for (std::size_t j = 0; j < n; ++j) indices[j] = j * count / n;  // count is a ray count: no overflow
  return indices;
}

Json stats_json(const AccelStats& stats) {
  Json json;
  json["triangles"] = stats.triangles;
  json["valid_triangles"] = stats.valid_triangles;
  json["nodes"] = stats.nodes;
  json["leaves"] = stats.leaves;
  json["max_depth"] = stats.max_depth;
  json["mean_leaf_triangles"] = stats.mean_leaf_triangles;
  json["max_leaf_triangles"] = stats.max_leaf_triangles;
  json["bytes_per_node"] = stats.bytes_per_node;
  json["node_bytes"] = stats.node_bytes;
  json["index_bytes"] = stats.index_bytes;
  json["triangle_bytes"] = stats.triangle_bytes;
  json["total_bytes"] = stats.total_bytes();
  json["bytes_per_triangle"] = stats.bytes_per_triangle();
  json["sah_cost"] = stats.sah_cost;
  json["sah_traversal_cost"] = stats.sah_traversal_cost;
  json["sah_triangle_cost"] = stats.sah_triangle_cost;
  json["build_ms_reported"] = stats.build_ms;
  if (stats.cells_per_axis[0] > 0) {
    json["cells_per_axis"] = stats.cells_per_axis;
    json["empty_cell_fraction"] = stats.empty_cell_fraction;
    json["references_per_triangle"] = stats.references_per_triangle;
  }
  return json;
}

Json cost_json(const std::vector<RayCost>& costs) {
  Json json;
  double nodes = 0, triangles = 0, largest = 0;
  for (const RayCost& cost : costs) {
    nodes += cost.nodes_visited;
    triangles += cost.triangles_tested;
    largest = std::max(largest, render::ray_cost(cost));
  }
  const double n = costs.empty() ? 1.0 : double(costs.size());
  json["rays"] = costs.size();
  json["mean_nodes_visited"] = nodes / n;
  json["mean_triangles_tested"] = triangles / n;
  json["mean_cost"] = (nodes + triangles) / n;
  json["p99_cost"] = render::cost_percentile(costs, 0.99);
  json["max_cost"] = largest;
  return json;
}

// Traces one ray set (the sample when `sampled`), `repeat` times or until the
// next run would take the kind past its time budget; records the answers on
// the sample rays.
Json trace_set(const Accelerator& accel, const RaySet& set, bool sampled, const BenchConfig& config,
               const std::vector<std::size_t>& sample_index, SampleAnswers& answers) {
  const std::vector<Ray>& rays = sampled ? set.sample : set.rays;
  const bool closest = is_closest_hit(set.kind);
  std::vector<Hit> hits(closest ? rays.size() : 0);
  std::vector<std::uint8_t> occluded(closest ? 0 : rays.size());
  std::vector<double> times;
  double total_ms = 0;
  const double budget_ms = config.max_seconds_per_kind * 1e3;
  for (unsigned run = 0; run < std::max(1u, config.repeat); ++run) {
    const auto start = Clock::now();
    if (closest) {
      accel.intersect(rays, hits);
    } else {
      accel.occluded(rays, occluded);
    }
    const double ms = ms_since(start);
    times.push_back(ms);
    total_ms += ms;
    if (total_ms + ms > budget_ms) break;
  }

  std::size_t hit_count = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) hit_count += closest ? hits[i].is_hit() : occluded[i] != 0;

  const std::size_t samples = sample_index.size();
  answers.hit.assign(samples, 0);
  answers.prim.assign(samples, kInvalidPrim);
  answers.t.assign(samples, 0.0f);
  for (std::size_t j = 0; j < samples; ++j) {
    const std::size_t i = sampled ? j : sample_index[j];
    if (closest) {
      answers.hit[j] = hits[i].is_hit() ? 1 : 0;
      answers.prim[j] = hits[i].prim;
      answers.t[j] = hits[i].t;
    } else {
      answers.hit[j] = occluded[i];
    }
  }
  std::size_t sample_hits = 0;
  for (std::uint8_t h : answers.hit) sample_hits += h;

  const double median_ms = median(times);
  Json json;
  json["query"] = closest ? "closest" : "any";
  json["rays"] = rays.size();
  json["runs"] = times.size();
  json["times_ms"] = times;
  json["median_ms"] = median_ms;
  json["mrays_per_s"] = median_ms > 0 ? double(rays.size()) / (median_ms * 1e3) : 0.0;
  json["hits"] = hit_count;
  json["hit_fraction"] = rays.empty() ? 0.0 : double(hit_count) / double(rays.size());
  json["sample_rays"] = samples;
  json["sample_hits"] = sample_hits;
  if (sampled) {
    json["full_set_rays"] = set.rays.size();
    json["median_ms_scaled_to_full_set"] =
        rays.empty() ? 0.0 : median_ms * double(set.rays.size()) / double(rays.size());
  }
  return json;
}

// Disagreements with naive on the sample: hit versus miss, and (closest hit)
// a different triangle at a different distance (the same t is a tie between
// triangles sharing the hit point, where either answer is right).
void compare_with_reference(Json& kind_json, const SampleAnswers& answers, const SampleAnswers* reference) {
  if (reference == nullptr) {
    kind_json["sample_hit_mismatches"] = nullptr;
    kind_json["sample_prim_mismatches"] = nullptr;
    return;
  }
  std::size_t hit_mismatches = 0, prim_mismatches = 0;
  for (std::size_t j = 0; j < answers.hit.size(); ++j) {
    if (answers.hit[j] != reference->hit[j]) {
      ++hit_mismatches;
    } else if (answers.hit[j] != 0 && answers.prim[j] != reference->prim[j]) {
      const float t0 = answers.t[j], t1 = reference->t[j];
      if (std::fabs(t0 - t1) > 1e-5f * std::max(std::fabs(t0), std::fabs(t1))) ++prim_mismatches;
    }
  }
  kind_json["sample_hit_mismatches"] = hit_mismatches;
  kind_json["sample_prim_mismatches"] = prim_mismatches;
}

double geometric_mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double log_sum = 0;
  for (double v : values) {
    if (!(v > 0)) return 0.0;
    log_sum += std::log(v);
  }
  return std::exp(log_sum / double(values.size()));
}

// Speedups over naive and ratios to Embree, per ray kind and as geometric
// means over the kinds.
void add_ratios(Json& results, const std::vector<RaySet>& sets) {
  const Json* naive = nullptr;
  const Json* embree = nullptr;
  for (const Json& entry : results) {
    if (entry["accel"] == "naive") naive = &entry;
    if (entry["accel"] == "embree") embree = &entry;
  }
  auto rate = [](const Json* entry, const char* kind) -> double {
    return entry != nullptr ? (*entry)["rays"][kind]["mrays_per_s"].get<double>() : 0.0;
  };
  for (Json& entry : results) {
    std::vector<double> over_naive, to_embree;
    for (const RaySet& set : sets) {
      const char* kind = gen::to_string(set.kind);
      Json& kind_json = entry["rays"][kind];
      const double mine = kind_json["mrays_per_s"].get<double>();
      const double naive_rate = rate(naive, kind), embree_rate = rate(embree, kind);
      kind_json["speedup_over_naive"] = naive_rate > 0 ? Json(mine / naive_rate) : Json(nullptr);
      kind_json["relative_to_embree"] = embree_rate > 0 ? Json(mine / embree_rate) : Json(nullptr);
      if (naive_rate > 0) over_naive.push_back(mine / naive_rate);
      if (embree_rate > 0) to_embree.push_back(mine / embree_rate);
    }
    entry["speedup_over_naive"] = over_naive.empty() ? Json(nullptr) : Json(geometric_mean(over_naive));
    entry["relative_to_embree"] = to_embree.empty() ? Json(nullptr) : Json(geometric_mean(to_embree));
  }
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw io::IoError(file, "cannot open for writing");
  out << text;
  out.close();
  if (!out) throw io::IoError(file, "write failed");
}

struct RunContext {
  const BenchConfig& config;
  std::vector<std::string> accels;  // rtaccel structures, naive first
  bool embree = false;
  Progress progress;
  std::filesystem::path images_dir;  // empty: no pictures
};

Json run_embree(const TriangleMesh& mesh, const std::vector<RaySet>& sets, const std::vector<std::size_t>& sample_index,
                const std::map<gen::RayKind, SampleAnswers>& reference, RunContext& context) {
  const BenchConfig& config = context.config;
  std::vector<std::string> device_configs = {""};
  if (config.embree_both_isas) device_configs.push_back("isa=avx2");
  Json best;
  double best_score = -1;
  Json tried = Json::array();
  for (const std::string& device_config : device_configs) {
    const std::string label = device_config.empty() ? "default" : device_config;
    Json attempt;
    attempt["device_config"] = label;
    try {
      context.progress.say("embree " + label, "build");
      EmbreeOptions options;
      options.device_config = device_config;
      options.quality = config.embree_quality;
      options.threads = config.threads;
      const auto start = Clock::now();
      const std::unique_ptr<Accelerator> tracer = make_embree_tracer(mesh, options);
      const double build_ms = ms_since(start);

      Json entry;
      entry["accel"] = "embree";
      entry["implementation"] = "embree";
      entry["sampled"] = false;
      entry["device_config"] = label;
      entry["build_quality"] = config.embree_quality;
      entry["robust"] = options.robust;
      entry["build_ms"] = build_ms;
      Json stats;
      stats["triangles"] = tracer->stats().triangles;
      stats["valid_triangles"] = tracer->stats().valid_triangles;
      entry["stats"] = stats;
      std::vector<double> rates;
      for (const RaySet& set : sets) {
        const char* kind = gen::to_string(set.kind);
        context.progress.say("embree " + label, std::string("trace ") + kind);
        SampleAnswers answers;
        Json kind_json = trace_set(*tracer, set, false, config, sample_index, answers);
        const auto ref = reference.find(set.kind);
        compare_with_reference(kind_json, answers, ref == reference.end() ? nullptr : &ref->second);
        rates.push_back(kind_json["mrays_per_s"].get<double>());
        entry["rays"][kind] = kind_json;
      }
      const double score = geometric_mean(rates);
      attempt["build_ms"] = build_ms;
      attempt["mrays_per_s_geomean"] = score;
      for (const RaySet& set : sets) {
        const char* kind = gen::to_string(set.kind);
        attempt["mrays_per_s"][kind] = entry["rays"][kind]["mrays_per_s"];
      }
      if (score > best_score) {
        best_score = score;
        best = entry;
      }
    } catch (const std::exception& e) {
      attempt["error"] = e.what();
    }
    tried.push_back(attempt);
  }
  if (best.is_null()) return best;
  best["device_configs_tried"] = tried;
  return best;
}

struct LoadedScene {
  std::string spec;
  std::string name;  // for file names; unique within the run
  TriangleMesh mesh;
  double load_ms = 0;
};

Json run_scene(const LoadedScene& loaded, RunContext& context) {
  const BenchConfig& config = context.config;
  const auto scene_start = Clock::now();
  const std::string& spec = loaded.spec;
  const TriangleMesh& mesh = loaded.mesh;
  Json scene;
  scene["spec"] = spec;
  scene["name"] = loaded.name;
  scene["load_ms"] = loaded.load_ms;
  auto start = Clock::now();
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

  // The ray sets, generated once with bvh-sah (the same rays for everyone).
  const std::vector<std::string> registered = accelerator_names();
  std::string generator_name = "bvh-sah";
  if (std::find(registered.begin(), registered.end(), generator_name) == registered.end()) {
    for (const std::string& name : registered) {
      if (name != "naive") {
        generator_name = name;
        break;
      }
    }
  }
  context.progress.say(generator_name, "build");
  build.accel = generator_name;
  start = Clock::now();
  std::unique_ptr<Accelerator> generator = make_accelerator(mesh, build);
  const double generator_build_ms = ms_since(start);

  context.progress.say(generator_name, "generate rays");
  gen::RayOptions ray_options;
  ray_options.width = config.width;
  ray_options.height = config.height;
  ray_options.seed = config.seed;
  const std::vector<Ray> primary = gen::generate_rays(gen::RayKind::primary, mesh, *generator, ray_options);
  std::vector<Hit> primary_hits(primary.size());
  generator->intersect(primary, primary_hits);

  std::size_t sample_size = config.naive_sample;
  if (config.naive_max_tests > 0 && validation.valid > 0) {
    const double affordable = std::floor(config.naive_max_tests / double(validation.valid));
    sample_size = std::min(sample_size, std::max(kMinNaiveSample, std::size_t(std::min(affordable, 1e9))));
  }
  const std::vector<std::size_t> sample_index = sample_indices(primary.size(), sample_size);
  std::vector<RaySet> sets;
  for (gen::RayKind kind : config.ray_kinds) {
    RaySet set;
    set.kind = kind;
    set.rays = kind == gen::RayKind::primary ? primary : gen::generate_rays(kind, mesh, *generator, ray_options);
    for (std::size_t i : sample_index) set.sample.push_back(set.rays[i]);
    sets.push_back(std::move(set));
  }
  scene["rays_per_kind"] = primary.size();
  scene["sample_rays"] = sample_index.size();
  const bool reuse_generator =
      std::find(context.accels.begin(), context.accels.end(), generator_name) != context.accels.end();
  if (!reuse_generator) generator.reset();

  std::map<gen::RayKind, SampleAnswers> reference;  // naive's answers, when naive runs
  std::map<std::string, std::vector<RayCost>> heat_costs;
  Json results = Json::array();
  for (const std::string& name : context.accels) {
    const bool sampled = name == "naive";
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
    Json entry;
    entry["accel"] = name;
    entry["implementation"] = "rtaccel";
    entry["sampled"] = sampled;
    entry["build_ms"] = build_ms;
    entry["stats"] = stats_json(accel->stats());

    for (const RaySet& set : sets) {
      const char* kind = gen::to_string(set.kind);
      context.progress.say(name, std::string("trace ") + kind);
      SampleAnswers answers;
      Json kind_json = trace_set(*accel, set, sampled, config, sample_index, answers);
      if (sampled) {
        compare_with_reference(kind_json, answers, &answers);
        reference[set.kind] = std::move(answers);
      } else {
        const auto ref = reference.find(set.kind);
        compare_with_reference(kind_json, answers, ref == reference.end() ? nullptr : &ref->second);
      }
      entry["rays"][kind] = kind_json;
    }

    // Per-ray work, once and untimed (closest-hit kinds only: the counting
    // variant is a closest-hit traversal, which would overstate any-hit work).
    bool counted_primary = false;
    for (const RaySet& set : sets) {
      if (!is_closest_hit(set.kind)) continue;
      const char* kind = gen::to_string(set.kind);
      context.progress.say(name, std::string("count ") + kind);
      // naive's count is known in advance (every valid triangle on every
      // ray): it is confirmed on the first few sample rays only.
      const std::span<const Ray> rays =
          sampled ? std::span<const Ray>(set.sample).first(std::min(set.sample.size(), kNaiveCountedRays))
                  : std::span<const Ray>(set.rays);
      std::vector<Hit> hits(rays.size());
      std::vector<RayCost> costs(rays.size());
      accel->intersect_counting(rays, hits, costs);
      entry["rays"][kind]["cost"] = cost_json(costs);
      if (set.kind == gen::RayKind::primary && !sampled) {
        heat_costs[name] = std::move(costs);
        counted_primary = true;
      }
    }
    if (!sampled && !counted_primary && !context.images_dir.empty()) {
      context.progress.say(name, "count primary (picture)");
      std::vector<Hit> hits(primary.size());
      std::vector<RayCost> costs(primary.size());
      accel->intersect_counting(primary, hits, costs);
      heat_costs[name] = std::move(costs);
    }
    results.push_back(std::move(entry));
  }
  generator.reset();

  if (context.embree) {
    Json entry = run_embree(mesh, sets, sample_index, reference, context);
    if (!entry.is_null()) results.push_back(std::move(entry));
  }
  add_ratios(results, sets);

  // Pictures: one shaded image, one heat map per structure on a common scale.
  if (!context.images_dir.empty()) {
    context.progress.say("-", "pictures");
    const std::string base = scene["name"].get<std::string>();
    const std::filesystem::path shaded = context.images_dir / (base + "-shaded.png");
    render::write_png(render::shaded_image(mesh, primary, primary_hits, config.width, config.height), shaded);
    scene["shaded_image"] = "images/" + shaded.filename().string();

    std::vector<RayCost> all;
    for (const auto& [name, costs] : heat_costs) all.insert(all.end(), costs.begin(), costs.end());
    const double scale_max = render::cost_percentile(all, 0.99);
    scene["heatmap_scale"] = {{"percentile", 99}, {"max_cost", scale_max}};
    for (Json& entry : results) {
      const std::string name = entry["accel"].get<std::string>();
      const auto found = heat_costs.find(name);
      if (found == heat_costs.end()) continue;
      render::HeatmapOptions options;
      options.scale_max = scale_max;
      options.title = name;
      const std::filesystem::path file = context.images_dir / (base + "-" + name + "-heatmap.png");
      render::write_png(render::heatmap_image(found->second, config.width, config.height, options), file);
      entry["heatmap_image"] = "images/" + file.filename().string();
    }
  }
  scene["results"] = std::move(results);
  scene["scene_ms"] = ms_since(scene_start);
  return scene;
}

Json build_options_json(const BuildOptions& build) {
  Json json;
  json["max_leaf_size"] = build.max_leaf_size;
  json["sah_max_leaf_size"] = build.sah_max_leaf_size;
  json["max_depth"] = build.max_depth;
  json["sah_bins"] = build.sah_bins;
  json["sah_traversal_cost"] = build.sah_traversal_cost;
  json["sah_triangle_cost"] = build.sah_triangle_cost;
  json["grid_lambda"] = build.grid_lambda;
  json["grid_max_cells"] = build.grid_max_cells;
  return json;
}

}  // namespace

Json run_bench(const BenchConfig& config) {
  const auto wall_start = Clock::now();
  if (config.width == 0 || config.height == 0) throw InvalidOptions("width and height must be at least 1");
  if (config.repeat == 0) throw InvalidOptions("repeat must be at least 1");
  if (config.ray_kinds.empty()) throw InvalidOptions("no ray kinds to trace");

  // Accelerators: registered names (naive first, as a reference), then Embree.
  const std::vector<std::string> registered = accelerator_names();
  std::vector<std::string> wanted = config.accels;
  if (wanted.empty()) {
    wanted = registered;
    if (embree_available()) wanted.push_back("embree");
  }
  std::set<std::string> chosen;
  bool embree = false;
  for (const std::string& name : wanted) {
    if (name == "embree") {
      if (!embree_available()) throw InvalidOptions("embree: this rtaccel was built without Embree 3");
      embree = true;
      continue;
    }
    if (std::find(registered.begin(), registered.end(), name) == registered.end()) {
      std::string known;
      for (const std::string& n : registered) known += (known.empty() ? "" : ", ") + n;
      throw InvalidOptions("unknown accelerator \"" + name + "\" (known: " + known + ", embree)");
    }
    chosen.insert(name);
  }
  std::vector<std::string> accels;
  for (const std::string& name : registered) {
    if (chosen.count(name) != 0) accels.push_back(name);
  }
  // naive first: its answers are the reference for everyone else.
  std::stable_partition(accels.begin(), accels.end(), [](const std::string& n) { return n == "naive"; });

  std::vector<gen::RayKind> kinds;
  for (gen::RayKind kind : config.ray_kinds) {
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
  }
  BenchConfig effective = config;
  effective.ray_kinds = kinds;
  const std::filesystem::path mesh_dir = config.mesh_dir.empty() ? default_mesh_dir() : config.mesh_dir;
  effective.scenes = config.scenes.empty() ? default_scenes(config.quick, mesh_dir) : config.scenes;

  std::filesystem::path images_dir;
  if (config.write_files) {
    std::error_code error;
    images_dir = config.out_dir / "images";
    std::filesystem::create_directories(images_dir, error);
    if (error) throw io::IoError(images_dir, "cannot create the folder: " + error.message());
  }
  RunContext run{effective, accels, embree, Progress(config.progress), images_dir};

  Json result;
  result["tool"] = "rtaccel bench";
  result["timestamp"] = utc_timestamp();
  result["machine"] = machine_json(resolved_threads(config.threads));
  Json& cfg = result["config"];
  cfg["scenes"] = effective.scenes;
  cfg["accels"] = accels;
  if (embree) cfg["accels"].push_back("embree");
  cfg["ray_kinds"] = Json::array();
  for (gen::RayKind kind : kinds) cfg["ray_kinds"].push_back(gen::to_string(kind));
  cfg["width"] = config.width;
  cfg["height"] = config.height;
  cfg["rays_per_kind"] = std::size_t(config.width) * config.height;
  cfg["threads_requested"] = config.threads;
  cfg["threads"] = resolved_threads(config.threads);
  cfg["repeat"] = config.repeat;
  cfg["max_seconds_per_kind"] = config.max_seconds_per_kind;
  cfg["naive_sample"] = config.naive_sample;
  cfg["naive_max_tests"] = config.naive_max_tests;
  cfg["seed"] = config.seed;
  cfg["quick"] = config.quick;
  cfg["mesh_dir"] = mesh_dir.string();
  cfg["embree_build_quality"] = config.embree_quality;
  cfg["embree_device_configs"] = config.embree_both_isas ? Json({"default", "isa=avx2"}) : Json({"default"});
  cfg["build_options"] = build_options_json(config.build);

  // Every scene is loaded first, so that a missing file or a bad spec is
  // reported before minutes of measurements rather than after them.
  std::vector<LoadedScene> loaded(effective.scenes.size());
  for (std::size_t s = 0; s < effective.scenes.size(); ++s) {
    run.progress.scene(s, effective.scenes.size(), effective.scenes[s]);
    run.progress.say("-", "load");
    const auto start = Clock::now();
    loaded[s].spec = effective.scenes[s];
    loaded[s].name = scene_file_name(effective.scenes[s]);
    for (int suffix = 2; std::any_of(loaded.begin(), loaded.begin() + std::ptrdiff_t(s),
                                     [&](const LoadedScene& other) { return other.name == loaded[s].name; });
         ++suffix) {
      loaded[s].name = scene_file_name(effective.scenes[s]);
      loaded[s].name.append(1, '-').append(std::to_string(suffix));
    }
    loaded[s].mesh = load_scene(effective.scenes[s]);
    loaded[s].load_ms = ms_since(start);
  }
  result["scenes"] = Json::array();
  for (std::size_t s = 0; s < loaded.size(); ++s) {
    run.progress.scene(s, loaded.size(), loaded[s].spec);
    result["scenes"].push_back(run_scene(loaded[s], run));
    loaded[s] = LoadedScene{};  // free the mesh
  }
  result["wall_s"] = ms_since(wall_start) / 1e3;

  if (config.write_files) {
    write_text(config.out_dir / "bench.json", result.dump(2) + "\n");
    write_text(config.out_dir / "report.md", format_report(result));
  }
  return result;
}

}  // namespace rtaccel::bench
