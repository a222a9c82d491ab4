#include "bench/pictures.hpp"

#include "rtaccel/render/image.hpp"
#include "rtaccel/render/render.hpp"

namespace rtaccel::bench {

void write_scene_pictures(const TriangleMesh& mesh, const SceneRays& rays,
                          const std::map<std::string, std::vector<RayCost>>& heat_costs, const BenchConfig& config,
                          const std::filesystem::path& images_dir, Json& scene, Json& results) {
  const std::string base = scene["name"].get<std::string>();
  const std::filesystem::path shaded = images_dir / (base + "-shaded.png");
  render::write_png(render::shaded_image(mesh, rays.primary, rays.primary_hits, config.width, config.height), shaded);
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
    const std::filesystem::path file = images_dir / (base + "-" + name + "-heatmap.png");
    render::write_png(render::heatmap_image(found->second, config.width, config.height, options), file);
    entry["heatmap_image"] = "images/" + file.filename().string();
  }
}

}  // namespace rtaccel::bench
