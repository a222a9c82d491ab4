// run_bench(): the options checked, the structures chosen, every scene loaded
// and then measured (scene_run.cpp), the animation section (animation.cpp),
// bench.json and report.md written.
#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "bench/animation.hpp"
#include "bench/bench.hpp"
#include "bench/clock.hpp"
#include "bench/builder_run.hpp"
#include "bench/html_report.hpp"
#include "bench/embree_tracer.hpp"
#include "bench/goal_run.hpp"
#include "bench/json_fields.hpp"
#include "bench/machine.hpp"
#include "bench/scene_run.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::bench {
namespace {

unsigned resolved_threads(unsigned requested) {
  if (requested != 0) return requested;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : hardware;
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw io::IoError(file, "cannot open for writing");
  out << text;
  out.close();
  if (!out) throw io::IoError(file, "write failed");
}

// The goal table's thread counts: the requested ones in order, each once;
// none requested: the run's own.
std::vector<unsigned> goal_thread_counts(const std::vector<unsigned>& requested, unsigned run_threads) {
  std::vector<unsigned> counts;
  for (unsigned threads : requested) {
    if (std::find(counts.begin(), counts.end(), threads) == counts.end()) counts.push_back(threads);
  }
  if (counts.empty()) counts.push_back(run_threads);
  return counts;
}

// The rtaccel structures to measure, in registration order with naive first
// (its answers are the reference for everyone else); `embree` says whether
// Embree is measured too. Empty config.accels: all of them.
std::vector<std::string> chosen_accelerators(const BenchConfig& config, bool& embree) {
  const std::vector<std::string> registered = accelerator_names();
  std::vector<std::string> wanted = config.accels;
  if (wanted.empty()) {
    wanted = registered;
    if (embree_available()) wanted.push_back("embree");
  }
  std::set<std::string> chosen;
  embree = false;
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
  std::stable_partition(accels.begin(), accels.end(), [](const std::string& n) { return n == "naive"; });
  return accels;
}

// Every scene, loaded before any is measured so that a missing file or a bad
// spec is reported before minutes of measurements rather than after them.
std::vector<LoadedScene> load_scenes(const std::vector<std::string>& specs, Progress& progress) {
  std::vector<LoadedScene> loaded(specs.size());
  for (std::size_t s = 0; s < specs.size(); ++s) {
    progress.scene(s, specs.size(), specs[s]);
    progress.say("-", "load");
    const auto start = Clock::now();
    loaded[s].spec = specs[s];
    loaded[s].name = scene_file_name(specs[s]);
    for (int suffix = 2; std::any_of(loaded.begin(), loaded.begin() + std::ptrdiff_t(s),
                                     [&](const LoadedScene& other) { return other.name == loaded[s].name; });
         ++suffix) {
      loaded[s].name = scene_file_name(specs[s]);
      loaded[s].name.append(1, '-').append(std::to_string(suffix));
    }
    loaded[s].mesh = load_scene(specs[s]);
    loaded[s].load_ms = ms_since(start);
  }
  return loaded;
}

}  // namespace

Json run_bench(const BenchConfig& config) {
  const auto wall_start = Clock::now();
  if (config.width == 0 || config.height == 0) throw InvalidOptions("width and height must be at least 1");
  if (config.repeat == 0) throw InvalidOptions("repeat must be at least 1");
  if (config.ray_kinds.empty()) throw InvalidOptions("no ray kinds to trace");

  bool embree = false;
  const std::vector<std::string> accels = chosen_accelerators(config, embree);
  if (animation_wanted(config)) check_animation_config(config.animation);
  const bool goal = goal_wanted(config, accels, embree);

  std::vector<gen::RayKind> kinds;
  for (gen::RayKind kind : config.ray_kinds) {
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
  }
  BenchConfig effective = config;
  effective.ray_kinds = kinds;
  const std::filesystem::path mesh_dir = config.mesh_dir.empty() ? default_mesh_dir() : config.mesh_dir;
  effective.scenes = config.scenes.empty() ? default_scenes(config.quick, mesh_dir) : config.scenes;
  effective.goal.enabled = goal;
  effective.goal.threads = goal_thread_counts(config.goal.threads, resolved_threads(config.threads));

  std::filesystem::path images_dir;
  if (config.write_files) {
    std::error_code error;
    images_dir = config.out_dir / "images";
    std::filesystem::create_directories(images_dir, error);
    if (error) throw io::IoError(images_dir, "cannot create the folder: " + error.message());
  }
  RunContext run{effective, accels, embree, Progress(config.progress), images_dir, resolved_threads(config.threads),
                 goal};

  Json result;
  result["tool"] = "rtaccel bench";
  result["timestamp"] = utc_timestamp();
  result["machine"] = machine_json(resolved_threads(config.threads));
  result["config"] = config_json(effective, accels, embree, mesh_dir, resolved_threads(config.threads));
  result["load_average"] = {{"start", load_average()}, {"end", nullptr}};

  std::vector<LoadedScene> loaded = load_scenes(effective.scenes, run.progress);
  result["scenes"] = Json::array();
  for (std::size_t s = 0; s < loaded.size(); ++s) {
    run.progress.scene(s, loaded.size(), loaded[s].spec);
    result["scenes"].push_back(run_scene(loaded[s], run));
    if (config.builders.enabled) {
      run.progress.say("-", "builders");
      if (!result.contains("builders")) result["builders"] = Json::array();
      result["builders"].push_back(run_builders(loaded[s].name, loaded[s].mesh, effective, run.threads, images_dir));
    }
    loaded[s] = LoadedScene{};  // free the mesh
  }
  if (animation_wanted(config)) {  // config: effective has the default scenes filled in
    result["animation"] = run_animation(effective, embree, mesh_dir, images_dir, run.progress);
  }
  result["wall_s"] = ms_since(wall_start) / 1e3;
  result["load_average"]["end"] = load_average();

  if (config.write_files) {
    write_text(config.out_dir / "bench.json", result.dump(2) + "\n");
    write_text(config.out_dir / "report.md", format_report(result));
    write_text(config.out_dir / "report.html", format_html_report(result, config.out_dir));
  }
  return result;
}

}  // namespace rtaccel::bench
