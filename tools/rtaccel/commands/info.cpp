// rtaccel info M | --scene S: facts about a mesh and the structure built
// over it, or about a scene file's two-level structure.
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/json_fields.hpp"
#include "commands.hpp"
#include "rtaccel/gen/scene_generators.hpp"

namespace rtaccel::cli {
namespace {

struct InfoArgs {
  std::string mesh;
  std::string scene;
  bool json = false;
  BuildOptions build;
};

// A float as the double with the float's shortest decimal form, so that JSON
// shows 0.1 rather than 0.10000000149011612.
double short_double(float value) {
  if (!std::isfinite(value)) return double(value);
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::strtod(std::string(text, result.ptr).c_str(), nullptr);
}

nlohmann::ordered_json to_json(Vec3f v) {
  return nlohmann::ordered_json::array({short_double(v.x), short_double(v.y), short_double(v.z)});
}


std::string format_vec(Vec3f v) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.6g, %.6g, %.6g)", double(v.x), double(v.y), double(v.z));
  return text;
}

std::string format_double(double value) {
  char text[48];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

void print_row(const std::string& label, const std::string& value) {
  std::printf("  %-22s %s\n", label.c_str(), value.c_str());
}

nlohmann::ordered_json bounds_json(const Aabb& bounds) {
  if (bounds.is_empty()) return nullptr;
  return {{"min", to_json(bounds.min)}, {"max", to_json(bounds.max)}};
}

void print_bounds(const Aabb& bounds) {
  if (bounds.is_empty()) {
    print_row("bounds", "(empty)");
  } else {
    print_row("bounds min", format_vec(bounds.min));
    print_row("bounds max", format_vec(bounds.max));
  }
}

void print_table(const InfoArgs& args, const TriangleMesh& mesh, const MeshValidation& check,
                 const Aabb& bounds, const AccelStats& s, double build_wall_ms) {
  std::printf("mesh %s\n", args.mesh.c_str());
  print_row("triangles", std::to_string(mesh.triangle_count()));
  print_row("vertices", std::to_string(mesh.positions.size()));
  print_row("valid triangles", std::to_string(check.valid));
  print_row("flagged triangles", std::to_string(check.flagged()));
  print_row("  index out of range", std::to_string(check.index_out_of_range));
  print_row("  non-finite", std::to_string(check.non_finite));
  print_row("  degenerate", std::to_string(check.degenerate));
  print_bounds(bounds);
  std::printf("accelerator %s\n", s.accel.c_str());
  print_row("triangles", std::to_string(s.triangles));
  print_row("valid triangles", std::to_string(s.valid_triangles));
  print_row("nodes", std::to_string(s.nodes));
  print_row("leaves", std::to_string(s.leaves));
  print_row("max depth", std::to_string(s.max_depth));
  print_row("mean leaf triangles", format_double(s.mean_leaf_triangles));
  print_row("max leaf triangles", std::to_string(s.max_leaf_triangles));
  print_row("node bytes", std::to_string(s.node_bytes));
  print_row("index bytes", std::to_string(s.index_bytes));
  print_row("triangle bytes", std::to_string(s.triangle_bytes));
  if (s.mesh_copy_bytes != 0) print_row("mesh copy bytes", std::to_string(s.mesh_copy_bytes));
  print_row("total bytes", std::to_string(s.total_bytes()));
  print_row("bytes per node", std::to_string(s.bytes_per_node));
  print_row("bytes per triangle", format_double(s.bytes_per_triangle()));
  print_row("SAH cost", format_double(s.sah_cost));
  print_row("SAH traversal cost", format_double(double(s.sah_traversal_cost)));
  print_row("SAH triangle cost", format_double(double(s.sah_triangle_cost)));
  if (s.cells_per_axis[0] > 0) {
    print_row("cells per axis", std::to_string(s.cells_per_axis[0]) + " x " + std::to_string(s.cells_per_axis[1]) +
                                    " x " + std::to_string(s.cells_per_axis[2]));
    print_row("empty cell fraction", format_double(s.empty_cell_fraction));
  }
  if (s.references_per_triangle > 0) print_row("references per triangle", format_double(s.references_per_triangle));
  print_row("triangle test", s.triangle_test);
  if (!s.simd.empty()) print_row("SIMD kernel", s.simd);
  print_row("build ms", format_double(s.build_ms));
  print_row("build ms (wall)", format_double(build_wall_ms));
}

int run_info_scene(const InfoArgs& args) {
  io::SceneDescription description = io::load_scene_file(args.scene);
  const std::size_t file_meshes = description.meshes.size();
  const std::size_t file_instances = description.instances.size();
  const auto build_start = std::chrono::steady_clock::now();
  const io::BuiltScene scene = build_scene(std::move(description), args.build);
  const double build_wall_ms = elapsed_ms(build_start);
  const SceneStats s = scene.stats();
  const Aabb bounds = scene.scene->bounds();

  if (!args.json) {
    std::printf("scene %s\n", args.scene.c_str());
    print_row("meshes in the file", std::to_string(file_meshes));
    print_row("instances in the file", std::to_string(file_instances));
    print_row("meshes in the scene", std::to_string(s.meshes));
    print_row("instances", std::to_string(s.instances));
    print_row("triangles", std::to_string(s.triangles));
    print_row("instanced triangles", std::to_string(s.instanced_triangles));
    print_bounds(bounds);
    std::printf("accelerator %s per mesh, binned-SAH BVH2 over the instances\n", args.build.accel.c_str());
    print_row("top-level nodes", std::to_string(s.top_level_nodes));
    print_row("total bytes", std::to_string(s.bytes));
    print_row("commit ms", format_double(s.commit_ms));
    print_row("top level ms", format_double(s.top_level_ms));
    print_row("build ms (wall)", format_double(build_wall_ms));
    std::fflush(stdout);
    return kExitOk;
  }
  nlohmann::ordered_json j;
  j["scene"] = args.scene;
  j["meshes_in_file"] = file_meshes;
  j["instances_in_file"] = file_instances;
  j["bounds"] = bounds_json(bounds);
  j["threads"] = resolved_threads(args.build.threads);
  j["build_ms_wall"] = build_wall_ms;
  j["stats"] = {{"accel", args.build.accel},
                {"meshes", s.meshes},
                {"instances", s.instances},
                {"triangles", s.triangles},
                {"instanced_triangles", s.instanced_triangles},
                {"top_level_nodes", s.top_level_nodes},
                {"bytes", s.bytes},
                {"commit_ms", s.commit_ms},
                {"top_level_ms", s.top_level_ms}};
  std::cout << j.dump() << '\n';
  return kExitOk;
}

int run_info(const InfoArgs& args) {
  require_mesh_or_scene(args.mesh, args.scene, "a mesh (M)");
  if (!args.scene.empty()) return run_info_scene(args);
  const TriangleMesh mesh = gen::load_mesh(args.mesh);
  const MeshValidation check = mesh.validate();
  const Aabb bounds = mesh.bounds();

  const auto build_start = std::chrono::steady_clock::now();
  const std::unique_ptr<Accelerator> accel = build_accelerator(mesh, args.build);
  const double build_wall_ms = elapsed_ms(build_start);
  const AccelStats stats = accel->stats();

  if (!args.json) {
    print_table(args, mesh, check, bounds, stats, build_wall_ms);
    std::fflush(stdout);
    return kExitOk;
  }
  nlohmann::ordered_json j;
  j["mesh"] = args.mesh;
  j["triangles"] = mesh.triangle_count();
  j["vertices"] = mesh.positions.size();
  j["valid_triangles"] = check.valid;
  j["flagged_triangles"] = {{"total", check.flagged()},
                            {"index_out_of_range", check.index_out_of_range},
                            {"non_finite", check.non_finite},
                            {"degenerate", check.degenerate}};
  j["bounds"] = bounds_json(bounds);
  j["threads"] = resolved_threads(args.build.threads);
  j["build_ms_wall"] = build_wall_ms;
  j["stats"] = bench::stats_json(stats);
  std::cout << j.dump() << '\n';
  return kExitOk;
}

}  // namespace

Command add_info_command(CLI::App& root) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* app = root.add_subcommand(
      "info", "Print facts about a mesh (counts, bounds, flagged triangles) and statistics of "
              "the structure built over it, or about a scene file's meshes, instances and structures");
  CLI::Option* mesh = app->add_option("mesh", args->mesh, "Mesh file or scene spec");
  add_scene_option(*app, args->scene, mesh);
  app->add_flag("--json", args->json, "Print one JSON object instead of a table");
  add_build_options(*app, args->build);
  return {app, [args] { return run_info(*args); }};
}

}  // namespace rtaccel::cli
