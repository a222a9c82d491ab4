// Scene selection for the bench: default scene lists, loading, file names.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "bench/bench.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/gen/subdivided_mesh.hpp"

namespace rtaccel::bench {

std::filesystem::path default_mesh_dir() {
  const char* dir = std::getenv("RTACCEL_MESH_DIR");
  if (dir != nullptr && *dir != '\0') return dir;
  return std::filesystem::path("cache") / "meshes";
}

std::vector<std::string> default_scenes(bool quick, const std::filesystem::path& mesh_dir) {
  std::vector<std::string> scenes;
  if (quick) {
    scenes = {"uniform:50000", "clustered:50000"};
  } else {
    scenes = {"uniform:1000000", "clustered:1000000"};
  }
  std::vector<std::string> real;
  for (const std::string& name : kRealMeshes) {
    const std::filesystem::path file = mesh_dir / name;
    std::error_code error;
    if (std::filesystem::is_regular_file(file, error) && std::filesystem::file_size(file, error) > 0 && !error) {
      real.push_back(file.string());
    }
  }
  if (real.empty()) {
    scenes.push_back(quick ? "sphere:50" : "sphere");
  } else if (quick) {
    scenes.push_back(real.front());
  } else {
    scenes.insert(scenes.end(), real.begin(), real.end());
  }
  return scenes;
}

TriangleMesh load_scene(const std::string& spec) {
  if (gen::is_procedural_mesh_spec(spec)) return gen::procedural_mesh(spec);
  if (gen::is_subdivided_mesh_spec(spec)) return gen::subdivided_mesh(spec);
  return gen::load_mesh(spec);
}

std::string scene_file_name(const std::string& spec) {
  // "subdivided:2:cache/meshes/bunny00.off" -> "bunny00-x16".
  if (gen::is_subdivided_mesh_spec(spec)) {
    const gen::SubdividedMeshSpec parsed = gen::parse_subdivided_mesh_spec(spec);
    return scene_file_name(parsed.file) + "-x" + std::to_string(std::size_t{1} << (2 * parsed.levels));
  }
  std::string base = spec;
  const bool generated = gen::is_scene_spec(spec) || gen::is_procedural_mesh_spec(spec);
  if (!generated) base = std::filesystem::path(spec).stem().string();
  std::string name;
  for (char c : base) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                      c == '.';
    name.push_back(keep ? c : '-');
  }
  if (name.empty()) name = "scene";
  return name;
}

}  // namespace rtaccel::bench
