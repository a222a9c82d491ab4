// The forest of the animation section, measured frame by frame: one Scene
// per mesh (one copy of each in memory), a forest Scene holding the ground
// and an instance per tree; Embree beside it with the same instances
// (RTC_GEOMETRY_TYPE_INSTANCE). Every frame every tree moves: set_transform
// on all and commit (timed: the top level's update), then primary rays, and
// diffuse and shadow rays from rtaccel's primary hits, traced by both
// (config.repeat times, interleaved, the fastest run kept); their answers are
// compared with each other's.
#pragma once

#include <filesystem>

#include "bench/bench.hpp"
#include "bench/progress.hpp"

namespace rtaccel::bench {

// The meshes the forest is made of: config.animation.forest_meshes, else the
// real meshes found in mesh_dir, else three procedural spheres.
std::vector<std::string> forest_mesh_specs(const AnimationConfig& animation, const std::filesystem::path& mesh_dir);

// bench.json's "animation"."forest".
Json run_forest(const std::vector<std::string>& mesh_specs, const BenchConfig& config, bool embree,
                const Progress& progress);

}  // namespace rtaccel::bench
