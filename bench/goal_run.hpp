// The goal table of one scene (issue 12): config.goal.accel (bvh8) through
// its batch queries and one ray per call against Embree at its best — build
// quality high, per cell the fastest of its query forms on its default ISA
// and on isa=avx2 — and against Embree's robust mode, on every ray kind and
// on each of config.goal.threads. See docs/bench.md, "Goal table".
#pragma once

#include <string>
#include <vector>

#include "bench/agreement.hpp"
#include "bench/bench.hpp"
#include "bench/ray_sets.hpp"
#include "bench/scene_run.hpp"

namespace rtaccel::bench {

// config.goal.enabled where set; else whether config.goal.accel and Embree
// are both measured. Throws InvalidOptions where it is asked for and cannot
// run (no Embree, an unknown structure, a thread count of 0).
bool goal_wanted(const BenchConfig& config, const std::vector<std::string>& accels, bool embree);

// The scene's "goal": Embree's builds (and the forms each device lacks),
// then one cell per thread count and ray set. run_accel: the run's own build
// of config.goal.accel on context.threads threads, traced for that thread
// count (nullptr: built here, as for every other thread count).
Json run_goal(const TriangleMesh& mesh, const SceneRays& rays, const ReferenceAnswers& reference,
              const Accelerator* run_accel, const RunContext& context);

}  // namespace rtaccel::bench
