// rtaccel render --mesh M | --scene S [--accel NAME] --mode shaded|heatmap|depth
// --out image.png: one picture of the mesh or scene from the primary-ray
// camera of `rtaccel rays`.
#include <iostream>
#include <memory>
#include <string>

#include "bench/bench.hpp"
#include "commands.hpp"
#include "rtaccel/render/render.hpp"

namespace rtaccel::cli {
namespace {

struct RenderArgs {
  std::string mesh;
  std::string scene;
  std::string mode = "shaded";
  std::string out;
  unsigned width = 512;
  unsigned height = 512;
  BuildOptions build;
};

int run_render_scene(const RenderArgs& args, render::RenderMode mode) {
  if (mode == render::RenderMode::heatmap)
    throw UsageError("--mode heatmap: traversal costs are counted for a single mesh's structure only; use --mesh, "
                     "or --mode shaded or depth with --scene");
  const io::BuiltScene scene = build_scene(io::load_scene_file(args.scene), args.build);
  const render::Image image = render::render_target(scene.trace_target(), mode, args.width, args.height);
  render::write_png(image, args.out);
  const SceneStats stats = scene.stats();
  std::cout << "wrote " << args.out << " (" << image.width() << 'x' << image.height() << ", "
            << render::to_string(mode) << ", " << args.build.accel << ", " << stats.instances << " instances of "
            << stats.meshes << " meshes, " << stats.instanced_triangles << " triangles)\n";
  return kExitOk;
}

int run_render(const RenderArgs& args) {
  require_mesh_or_scene(args.mesh, args.scene, "--mesh");
  const render::RenderMode mode = render::parse_render_mode(args.mode);
  if (!args.scene.empty()) return run_render_scene(args, mode);
  const TriangleMesh mesh = bench::load_scene(args.mesh);
  const std::unique_ptr<Accelerator> accel = build_accelerator(mesh, args.build);
  const render::Image image = render::render_mesh(mesh, *accel, mode, args.width, args.height);
  render::write_png(image, args.out);
  std::cout << "wrote " << args.out << " (" << image.width() << 'x' << image.height() << ", "
            << render::to_string(mode) << ", " << args.build.accel << ", " << mesh.triangle_count()
            << " triangles)\n";
  return kExitOk;
}

}  // namespace

Command add_render_command(CLI::App& root) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* app = root.add_subcommand(
      "render", "Render a mesh or a scene file to a PNG: shaded, depth, or a heat map of traversal cost per pixel (nodes "
                "visited plus triangles tested, with a colour bar)");
  CLI::Option* mesh =
      app->add_option("--mesh", args->mesh, "Mesh file or scene spec (uniform:N, clustered:N, sphere[:S])");
  add_scene_option(*app, args->scene, mesh);
  app->add_option("--mode", args->mode, "What to draw (heatmap: --mesh only)")
      ->check(CLI::IsMember({"shaded", "heatmap", "depth"}))
      ->capture_default_str();
  app->add_option("--out", args->out, "PNG file to write")->required();
  app->add_option("--width", args->width, "Image width in pixels (one primary ray per pixel)")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 8192u))
      ->capture_default_str();
  app->add_option("--height", args->height,
                  "Image height in pixels (a heat map adds its colour bar below)")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 8192u))
      ->capture_default_str();
  add_build_options(*app, args->build);
  return {app, [args] { return run_render(*args); }};
}

}  // namespace rtaccel::cli
