// A scene's pictures: the shaded image of the primary rays, and one heat map
// of per-ray work per structure, all on one colour scale so that the maps
// compare at a glance.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/ray_sets.hpp"

namespace rtaccel::bench {

// Writes images_dir/NAME-shaded.png and images_dir/NAME-ACCEL-heatmap.png for
// every structure in heat_costs (its primary rays' costs), NAME being
// scene["name"]; the scale tops out at the 99th percentile of all of them.
// Records shaded_image and heatmap_scale in scene and heatmap_image in the
// matching entries of results (paths relative to the report).
void write_scene_pictures(const TriangleMesh& mesh, const SceneRays& rays,
                          const std::map<std::string, std::vector<RayCost>>& heat_costs, const BenchConfig& config,
                          const std::filesystem::path& images_dir, Json& scene, Json& results);

}  // namespace rtaccel::bench
