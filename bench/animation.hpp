// The animation section of a bench run (config.animation): each motion of a
// mesh measured frame by frame (motion_run.hpp) with its threshold table
// (threshold_choice.hpp) and its chart of trace speed against frame, and
// the forest of moving instances (forest_run.hpp).
#pragma once

#include <filesystem>
#include <string>

#include "bench/bench.hpp"
#include "bench/line_chart.hpp"
#include "bench/progress.hpp"

namespace rtaccel::bench {

// Whether run_bench runs the section: config.animation.enabled, or where it
// is not set, whether the scenes and the accelerators are the defaults.
bool animation_wanted(const BenchConfig& config);

// Throws InvalidOptions for an animation config that cannot run (no frames
// or rays, a threshold below 1, an unknown motion), so that run_bench
// reports it before measuring anything.
void check_animation_config(const AnimationConfig& animation);

// The mesh the motions deform: config.animation.mesh, else armadillo.off,
// else bunny00.off in mesh_dir, else sphere:50.
std::string animation_mesh(const AnimationConfig& animation, const std::filesystem::path& mesh_dir);

// bench.json's "animation": "config", "motions" (one entry per motion, its
// chart under images_dir when that is not empty) and "forest".
// A motion's entry of bench.json as a chart: Mrays/s per frame, one line
// per mode (a running mean over about a tenth of the frames).
LineChart motion_chart(const Json& motion);

Json run_animation(const BenchConfig& config, bool embree, const std::filesystem::path& mesh_dir,
                   const std::filesystem::path& images_dir, Progress& progress);

}  // namespace rtaccel::bench
