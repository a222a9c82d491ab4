// bench.json's renderings of the library's structs and of the run's
// configuration: one place that fixes each key's name.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench.hpp"

namespace rtaccel::bench {

// AccelStats as JSON (the grid's cell figures only for the grid): an entry's
// "stats" in bench.json and `rtaccel info --json`'s "stats".
Json stats_json(const AccelStats& stats);

// A ray kind's "cost": mean nodes visited and triangles tested per ray, and
// the p99 and largest per-ray cost (render::ray_cost).
Json cost_json(const std::vector<RayCost>& costs);

// "config"."build_options".
Json build_options_json(const BuildOptions& build);

// "config"."goal": the goal table's settings, its thread counts resolved.
Json goal_config_json(const GoalConfig& goal);

// "config": `effective` is the config with the scenes and ray kinds resolved
// (defaults filled in, duplicates dropped); accels are the rtaccel structures
// measured, naive first; threads is config.threads resolved.
Json config_json(const BenchConfig& effective, const std::vector<std::string>& accels, bool embree,
                 const std::filesystem::path& mesh_dir, unsigned threads);

}  // namespace rtaccel::bench
