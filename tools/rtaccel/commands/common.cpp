// Options and helpers shared by the subcommands.
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <utility>

#include "commands.hpp"

namespace rtaccel::cli {

const CLI::Validator& decimal_validator() {
  static const CLI::Validator validator(
      [](std::string& text) -> std::string {
        if (text.empty()) return "expected a non-negative decimal integer, got an empty value";
        for (char c : text) {
          if (c < '0' || c > '9') {
            return "expected a non-negative decimal integer, got \"" + text + "\"";
          }
        }
        const std::size_t first = text.find_first_not_of('0');
        text = first == std::string::npos ? "0" : text.substr(first);
        // Larger than any 64-bit value: strtoull would silently saturate.
        if (text.size() > 20 || (text.size() == 20 && text > "18446744073709551615")) {
          return "value " + text + " is too large";
        }
        return {};
      },
      "", "DECIMAL");
  return validator;
}

const CLI::Validator& finite_validator() {
  static const CLI::Validator validator(
      [](std::string& text) -> std::string {
        std::size_t used = 0;
        double value = 0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !std::isfinite(value)) {
          return "expected a finite number, got \"" + text + "\"";
        }
        return {};
      },
      "", "FINITE");
  return validator;
}

void add_build_options(CLI::App& app, BuildOptions& options, bool with_accel) {
  if (with_accel) {
    app.add_option("--accel", options.accel,
                   "Acceleration structure to build (see `rtaccel accels`)")
        ->capture_default_str();
  }
  static const std::map<std::string, TriangleTest> kTriangleTests = {
      {"watertight", TriangleTest::watertight}, {"moller-trumbore", TriangleTest::moller_trumbore}};
  app.add_option("--triangle-test", options.triangle_test,
                 "Ray-triangle test: watertight (Woop et al. 2013) or moller-trumbore")
      ->transform(CLI::CheckedTransformer(kTriangleTests))
      ->default_str("watertight");
  app.add_option("--threads", options.threads,
                 "Threads for building and tracing; 0 = all hardware threads")
      ->check(decimal_validator())
      ->check(CLI::Range(0u, 4096u))
      ->capture_default_str();
  // --leaf-size sets the leaf limit of both BVH builders; --sah-leaf-size,
  // defined after it so that its callback runs later, overrides bvh-sah's.
  app.add_option_function<unsigned>(
         "--leaf-size",
         [&options](const unsigned& size) {
           options.max_leaf_size = size;
           options.sah_max_leaf_size = size;
         },
         "BVH: most triangles in a leaf (bvh-median splits larger nodes, bvh-sah never makes "
         "larger leaves); default " +
             std::to_string(options.max_leaf_size) + " for bvh-median, " +
             std::to_string(options.sah_max_leaf_size) + " for bvh-sah")
      ->check(decimal_validator());
  app.add_option("--sah-leaf-size", options.sah_max_leaf_size,
                 "bvh-sah only: most triangles in a leaf (overrides --leaf-size)")
      ->check(decimal_validator())
      ->capture_default_str();
  app.add_option("--max-depth", options.max_depth, "BVH: a node at this depth becomes a leaf")
      ->check(decimal_validator())
      ->capture_default_str();
  app.add_option("--sah-bins", options.sah_bins, "Binned SAH: bins per axis")
      ->check(decimal_validator())
      ->capture_default_str();
  app.add_option("--sah-traversal-cost", options.sah_traversal_cost,
                 "SAH cost of traversing one node")
      ->check(finite_validator())
      ->capture_default_str();
  app.add_option("--sah-triangle-cost", options.sah_triangle_cost,
                 "SAH cost of testing one triangle")
      ->check(finite_validator())
      ->capture_default_str();
  app.add_option("--spatial-split-budget", options.spatial_split_budget,
                 "bvh-sbvh: most extra triangle references, as a fraction of the triangles (0 = no spatial splits)")
      ->check(finite_validator())
      ->capture_default_str();
  app.add_option("--wide-isa", options.wide_isa,
                 "bvh4/bvh8: SIMD kernel (auto = the widest the CPU has: avx512, avx2, portable)")
      ->check(CLI::IsMember({"auto", "portable", "avx2", "avx512"}))
      ->capture_default_str();
  app.add_option("--wide-builder", options.wide_builder,
                 "bvh4/bvh8: the binary tree under the wide one: sah (binned SAH) or morton (a linear BVH: "
                 "several times faster to build, slower to trace)")
      ->check(CLI::IsMember({"sah", "morton"}))
      ->capture_default_str();
  app.add_option("--grid-lambda", options.grid_lambda,
                 "Grid: about this many cells per triangle")
      ->check(finite_validator())
      ->capture_default_str();
  app.add_option("--grid-max-cells", options.grid_max_cells, "Grid: most cells in all")
      ->check(decimal_validator())
      ->capture_default_str();
}

namespace {

// Rethrows a builder option's InvalidOptions with the flag that sets it.
[[noreturn]] void rethrow_naming_flag(const InvalidOptions& e) {
  static const std::pair<const char*, const char*> kFlags[] = {
      {"max_leaf_size", "--leaf-size"},
      {"sah_max_leaf_size", "--sah-leaf-size"},
      {"max_depth", "--max-depth"},
      {"sah_bins", "--sah-bins"},
      {"sah_traversal_cost", "--sah-traversal-cost"},
      {"sah_triangle_cost", "--sah-triangle-cost"},
      {"spatial_split_budget", "--spatial-split-budget"},
      {"threads", "--threads"},
      {"grid_lambda", "--grid-lambda"},
      {"grid_max_cells", "--grid-max-cells"},
  };
  const std::string message = e.what();
  for (const auto& [field, flag] : kFlags) {
    const std::string prefix = std::string(field) + ' ';
    if (message.rfind(prefix, 0) == 0) throw InvalidOptions(std::string(flag) + ": " + message);
  }
  throw e;
}

}  // namespace

std::unique_ptr<Accelerator> build_accelerator(const TriangleMesh& mesh, const BuildOptions& options) {
  try {
    return make_accelerator(mesh, options);
  } catch (const InvalidOptions& e) {
    rethrow_naming_flag(e);
  }
}

io::BuiltScene build_scene(io::SceneDescription description, const BuildOptions& options) {
  SceneOptions scene_options;
  scene_options.build = options;
  try {
    return io::build_scene(std::move(description), scene_options);
  } catch (const InvalidOptions& e) {
    rethrow_naming_flag(e);
  }
}

CLI::Option* add_scene_option(CLI::App& app, std::string& scene, CLI::Option* mesh) {
  return app
      .add_option("--scene", scene,
                  "Scene file instead of a mesh: a JSON scene of meshes and their instances (.json), or a file "
                  "whose node hierarchy places its meshes (glTF, ...); see docs/file-formats.md")
      ->excludes(mesh);
}

void require_mesh_or_scene(const std::string& mesh, const std::string& scene, const std::string& mesh_name) {
  if (mesh.empty() && scene.empty()) throw UsageError(mesh_name + " or --scene is required");
}

unsigned resolved_threads(unsigned requested) {
  if (requested != 0) return requested;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : hardware;
}

double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

std::optional<ResidentMemory> resident_memory() {
  std::ifstream status("/proc/self/status");
  ResidentMemory memory;
  bool current = false, peak = false;
  for (std::string line; std::getline(status, line);) {
    // "VmRSS:     1234 kB"
    const auto kilobytes = [&]() { return std::size_t(std::stoull(line.substr(line.find(':') + 1))) * 1024; };
    if (line.rfind("VmRSS:", 0) == 0) memory.current = kilobytes(), current = true;
    if (line.rfind("VmHWM:", 0) == 0) memory.peak = kilobytes(), peak = true;
  }
  if (!current || !peak) return std::nullopt;
  return memory;
}

bool reset_peak_resident_memory() {
  std::ofstream clear_refs("/proc/self/clear_refs");
  clear_refs << "5";
  clear_refs.flush();
  return bool(clear_refs);
}

}  // namespace rtaccel::cli
