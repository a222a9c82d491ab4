// The pieces of a scene that both the terminal tables and report.md show,
// read from run_bench()'s JSON.
#pragma once

#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/text_table.hpp"

namespace rtaccel::bench {

// config.ray_kinds, as names.
std::vector<std::string> ray_kinds(const Json& result);

// "naive*" for the sampled structure, "embree (isa=avx2)" with its device config.
std::string display_name(const Json& entry);

// The closest-hit kind whose per-ray work the tables show: primary when run;
// "" when only shadow rays ran.
std::string cost_kind(const std::vector<std::string>& kinds);

// Build time, nodes, leaves, depth, memory and SAH cost per structure.
Table structure_table(const Json& scene);

// Mrays/s per kind, work per ray (cost_kind), and the ratios to naive and to
// Embree: per kind when per_kind_ratios, else their geometric means.
Table rays_table(const Json& scene, const std::vector<std::string>& kinds, bool per_kind_ratios);

// "uniform:1000: 1,000 triangles, 65,536 rays per kind, 2 threads".
std::string scene_heading(const Json& result, const Json& scene);

// The lines under a scene's tables: naive's sample, the grid's cells,
// Embree's device configs, and the agreement with naive.
std::vector<std::string> scene_notes(const Json& result, const Json& scene);

}  // namespace rtaccel::bench
