// rtaccel build --mesh M --out S.rtaccel: build a structure once and save it,
// so that later runs (trace --structure) load it instead of rebuilding.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/structure_file.hpp"

namespace rtaccel::cli {
namespace {

struct BuildArgs {
  std::string mesh;
  std::string out;
  BuildOptions build;
};

int run_build(const BuildArgs& args) {
  // Before the mesh is read and built: only the wide BVHs can be saved
  // (Accelerator::save), and a large build is a long wait for that error.
  if (args.build.accel != "bvh4" && args.build.accel != "bvh8")
    throw InvalidOptions(args.build.accel + " cannot be saved (bvh4 and bvh8 can)");
  const TriangleMesh mesh = gen::load_mesh(args.mesh);
  // The build's own peak: resident memory at its highest during the build,
  // less what the process held before it (the mesh, the libraries).
  const bool peak_reset = reset_peak_resident_memory();
  const std::optional<ResidentMemory> before = resident_memory();
  const auto build_start = std::chrono::steady_clock::now();
  const std::unique_ptr<Accelerator> accel = build_accelerator(mesh, args.build);
  const double build_ms = elapsed_ms(build_start);
  const std::optional<ResidentMemory> after = resident_memory();
  const auto save_start = std::chrono::steady_clock::now();
  io::write_structure_file(args.out, *accel);
  const double save_ms = elapsed_ms(save_start);
  const AccelStats stats = accel->stats();
  nlohmann::ordered_json line;
  line["accel"] = stats.accel;
  line["mesh"] = args.mesh;
  line["triangles"] = stats.triangles;
  line["threads"] = resolved_threads(args.build.threads);
  line["build_ms"] = build_ms;
  line["save_ms"] = save_ms;
  line["structure_bytes"] = stats.total_bytes();
  if (peak_reset && before && after && after->peak >= before->current)
    line["peak_build_bytes"] = after->peak - before->current;
  line["file_bytes"] = std::filesystem::file_size(args.out);
  line["out"] = args.out;
  std::cout << line.dump() << '\n';
  return kExitOk;
}

}  // namespace

Command add_build_command(CLI::App& root) {
  auto args = std::make_shared<BuildArgs>();
  CLI::App* app = root.add_subcommand(
      "build", "Build a structure over a mesh and save it (.rtaccel) for `rtaccel trace --structure`; "
               "bvh4 and bvh8 can be saved. Prints one JSON line");
  app->add_option("--mesh", args->mesh, "Mesh file or scene spec")->required();
  app->add_option("--out", args->out, ".rtaccel file to write")->required();
  add_build_options(*app, args->build);
  return {app, [args] { return run_build(*args); }};
}

}  // namespace rtaccel::cli
