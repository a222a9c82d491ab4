// One cell of the goal table: one ray set on one thread count, rtaccel's
// structure (batch and one ray per call) against the Embree forms the
// FormChoice names (goal_probe.hpp), plain and robust: every contender timed
// in interleaved rounds on the whole set (interleaved_timing.hpp), Mrays/s
// at the median run, answers checked against naive's on the sample rays.
#pragma once

#include <cstddef>
#include <vector>

#include "bench/agreement.hpp"
#include "bench/bench.hpp"
#include "bench/goal_probe.hpp"
#include "bench/progress.hpp"
#include "bench/ray_sets.hpp"

namespace rtaccel::bench {

// What the cells of one thread count trace with.
struct GoalTracers {
  unsigned threads = 1;
  const Accelerator* batch = nullptr;   // the goal structure's batch queries
  const Accelerator* single = nullptr;  // the same structure, one ray per call
  const EmbreeCandidates* embree = nullptr;
};

// The cell's entry in the scene's goal "cells": the structure's two
// measurements, per Embree variant its best and its fastest rtcIntersect1,
// every form measured on the whole set and every form tried (the probe's
// rates, or the whole set's), and the ratios. `reference`: naive's answers on the
// sample rays (nullptr: not checked).
Json measure_goal_cell(const RaySet& set, const std::vector<std::size_t>& sample_index,
                       const SampleAnswers* reference, const GoalTracers& tracers, const FormChoice& choice,
                       const BenchConfig& config, const Progress& progress);

}  // namespace rtaccel::bench
