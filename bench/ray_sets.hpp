// The rays of one scene, generated once so that every structure (and Embree)
// traces the same ones: per ray kind the full set and the evenly spaced
// sample that naive traces and every answer is checked on.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "bench/bench.hpp"

namespace rtaccel::bench {

struct RaySet {
  gen::RayKind kind = gen::RayKind::primary;
  std::vector<Ray> rays;    // the full set
  std::vector<Ray> sample;  // rays[sample_index[j]]
};

// Shadow rays ask any-hit (occluded); every other kind asks closest hit.
inline bool is_closest_hit(gen::RayKind kind) { return kind != gen::RayKind::shadow; }

// Evenly spaced indices: j * count / n for j < n = min(wanted, count).
std::vector<std::size_t> sample_indices(std::size_t count, std::size_t wanted);

// config.naive_sample, cut (to no fewer than 64 rays) where naive would need
// more than config.naive_max_tests triangle tests per ray set.
std::size_t naive_sample_size(const BenchConfig& config, std::size_t valid_triangles);

// The structure that generates the rays: bvh-sah, or where it is not
// registered the first registered structure other than naive.
std::string ray_generator_name();

struct SceneRays {
  std::vector<Ray> primary;               // always generated: the pictures' rays
  std::vector<Hit> primary_hits;          // the generator's, for the shaded picture
  std::vector<std::size_t> sample_index;  // into every set's rays
  std::vector<RaySet> sets;               // one per config.ray_kinds, in order
};

// Generates the primary rays and then every kind of config.ray_kinds with
// `generator` (built on `mesh`), and picks the sample (naive_sample_size).
SceneRays generate_scene_rays(const TriangleMesh& mesh, const Accelerator& generator, const BenchConfig& config,
                              std::size_t valid_triangles);

}  // namespace rtaccel::bench
