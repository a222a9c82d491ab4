#include "bench/ray_sets.hpp"

#include <algorithm>
#include <cmath>

namespace rtaccel::bench {
namespace {

// The smallest naive sample naive_max_tests may cut it to.
constexpr std::size_t kMinNaiveSample = 64;

}  // namespace

std::vector<std::size_t> sample_indices(std::size_t count, std::size_t wanted) {
  const std::size_t n = std::min(count, wanted);
  std::vector<std::size_t> indices(n);
  for (std::size_t j = 0; j < n; ++j) indices[j] = j * count / n;  // count is a ray count: no overflow
  return indices;
}

std::size_t naive_sample_size(const BenchConfig& config, std::size_t valid_triangles) {
  std::size_t sample_size = config.naive_sample;
  if (config.naive_max_tests > 0 && valid_triangles > 0) {
    const double affordable = std::floor(config.naive_max_tests / double(valid_triangles));
    sample_size = std::min(sample_size, std::max(kMinNaiveSample, std::size_t(std::min(affordable, 1e9))));
  }
  return sample_size;
}

std::string ray_generator_name() {
  const std::vector<std::string> registered = accelerator_names();
  std::string generator_name = "bvh-sah";
  if (std::find(registered.begin(), registered.end(), generator_name) == registered.end()) {
    for (const std::string& name : registered) {
      if (name != "naive") {
        generator_name = name;
        break;
      }
    }
  }
  return generator_name;
}

SceneRays generate_scene_rays(const TriangleMesh& mesh, const Accelerator& generator, const BenchConfig& config,
                              std::size_t valid_triangles) {
  gen::RayOptions ray_options;
  ray_options.width = config.width;
  ray_options.height = config.height;
  ray_options.seed = config.seed;
  SceneRays scene_rays;
  scene_rays.primary = gen::generate_rays(gen::RayKind::primary, mesh, generator, ray_options);
  scene_rays.primary_hits.resize(scene_rays.primary.size());
  generator.intersect(scene_rays.primary, scene_rays.primary_hits);

  scene_rays.sample_index = sample_indices(scene_rays.primary.size(), naive_sample_size(config, valid_triangles));
  for (gen::RayKind kind : config.ray_kinds) {
    RaySet set;
    set.kind = kind;
    set.rays = kind == gen::RayKind::primary ? scene_rays.primary
                                             : gen::generate_rays(kind, mesh, generator, ray_options);
    for (std::size_t i : scene_rays.sample_index) set.sample.push_back(set.rays[i]);
    scene_rays.sets.push_back(std::move(set));
  }
  return scene_rays;
}

}  // namespace rtaccel::bench
