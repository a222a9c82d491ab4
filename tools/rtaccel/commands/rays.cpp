// rtaccel rays KIND --mesh M | --scene S --out R.rays: generate a ray set
// for a mesh or a scene file.
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/ray_files.hpp"

namespace rtaccel::cli {
namespace {

// 100 million rays are 3.2 GB of .rays file.
constexpr std::uint64_t kMaxRays = 100'000'000;

struct RaysArgs {
  std::string kind;
  std::string mesh;
  std::string scene;
  std::string out;
  gen::RayOptions rays;
  BuildOptions build;
};

int run_rays(const RaysArgs& args) {
  require_mesh_or_scene(args.mesh, args.scene, "--mesh");
  const gen::RayKind kind = gen::parse_ray_kind(args.kind);
  const std::uint64_t count = std::uint64_t(args.rays.width) * args.rays.height;
  if (count > kMaxRays) {
    throw UsageError("--width " + std::to_string(args.rays.width) + " --height " +
                     std::to_string(args.rays.height) + " asks for " + std::to_string(count) +
                     " rays, more than the limit of " + std::to_string(kMaxRays));
  }
  std::vector<Ray> rays;
  std::string described;
  if (args.scene.empty()) {
    const TriangleMesh mesh = gen::load_mesh(args.mesh);
    // The accelerator finds the primary hits that diffuse and shadow rays start from.
    const std::unique_ptr<Accelerator> accel = build_accelerator(mesh, args.build);
    rays = gen::generate_rays(kind, mesh, *accel, args.rays);
    described = args.mesh + " (" + std::to_string(mesh.triangle_count()) + " triangles)";
  } else {
    const io::BuiltScene scene = build_scene(io::load_scene_file(args.scene), args.build);
    rays = gen::generate_rays(kind, scene.trace_target(), args.rays);
    const SceneStats stats = scene.stats();
    described = args.scene + " (" + std::to_string(stats.instanced_triangles) + " triangles in " +
                std::to_string(stats.instances) + " instances)";
  }
  if (rays.size() != count) {
    throw std::runtime_error("generated " + std::to_string(rays.size()) + " rays instead of " +
                             std::to_string(count));
  }
  io::write_rays(args.out, rays);
  std::cout << "wrote " << rays.size() << ' ' << gen::to_string(kind) << " rays ("
            << args.rays.width << 'x' << args.rays.height << ", seed " << args.rays.seed
            << ") for " << described << " to " << args.out << '\n';
  return kExitOk;
}

}  // namespace

Command add_rays_command(CLI::App& root) {
  auto args = std::make_shared<RaysArgs>();
  CLI::App* app = root.add_subcommand(
      "rays", "Generate a .rays file: primary (pinhole camera), diffuse (one cosine-weighted "
              "bounce), shadow (toward a point light) or random rays");
  app->add_option("kind", args->kind, "Ray kind")
      ->required()
      ->check(CLI::IsMember({"primary", "diffuse", "shadow", "random"}));
  CLI::Option* mesh = app->add_option("--mesh", args->mesh, "Mesh file or scene spec");
  add_scene_option(*app, args->scene, mesh);
  app->add_option("--out", args->out, ".rays file to write")->required();
  app->add_option("--width", args->rays.width, "Image width in pixels (one ray per pixel)")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 65536u))
      ->capture_default_str();
  app->add_option("--height", args->rays.height, "Image height in pixels")
      ->check(decimal_validator())
      ->check(CLI::Range(1u, 65536u))
      ->capture_default_str();
  app->add_option("--seed", args->rays.seed, "Random seed")
      ->check(decimal_validator())
      ->capture_default_str();
  add_build_options(*app, args->build);
  return {app, [args] { return run_rays(*args); }};
}

}  // namespace rtaccel::cli
