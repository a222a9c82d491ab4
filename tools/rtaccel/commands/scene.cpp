// rtaccel scene SPEC OUT.obj: generate (or load) a mesh and write it as OBJ.
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/mesh_import.hpp"

namespace rtaccel::cli {
namespace {

struct SceneArgs {
  std::string spec;
  std::string out;
};

int run_scene(const SceneArgs& args) {
  const TriangleMesh mesh = gen::load_mesh(args.spec);
  io::write_obj(mesh, args.out);
  std::cout << "wrote " << mesh.triangle_count() << " triangles (" << mesh.positions.size()
            << " vertices) of " << args.spec << " to " << args.out << '\n';
  return kExitOk;
}

}  // namespace

Command add_scene_command(CLI::App& root) {
  auto args = std::make_shared<SceneArgs>();
  CLI::App* app = root.add_subcommand(
      "scene", "Generate a scene (uniform:N[:SEED], clustered:N[:SEED]) or load a mesh, and "
               "write it as a Wavefront OBJ file");
  app->add_option("spec", args->spec, "Scene spec or mesh file")->required();
  app->add_option("out", args->out, "OBJ file to write")->required();
  return {app, [args] { return run_scene(*args); }};
}

}  // namespace rtaccel::cli
