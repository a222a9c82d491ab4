// Which of Embree's query forms a goal cell measures on the whole set: by
// default the probe's two fastest (and rtcIntersect1's fastest device), or
// every form (GoalConfig::Forms::all). The probe traces every form of every device
// on a subset of the set's rays on one thread: the forms differ in the work
// per ray only (the bench, not Embree, splits a batch over threads), and one
// thread is the least disturbed by other load on a shared machine; so one
// probe per ray set serves the cells of every thread count.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bench/bench.hpp"
#include "bench/embree_tracer.hpp"
#include "bench/progress.hpp"
#include "bench/ray_sets.hpp"

namespace rtaccel::bench {

// One Embree query form on one device, traced on a given thread count.
struct EmbreeCandidate {
  std::string device_config;  // "default" or "isa=avx2"
  EmbreeQuery query = EmbreeQuery::single;
  std::unique_ptr<Accelerator> tracer;
};

// Embree's candidates on one thread count: plain (RTC_SCENE_FLAG_NONE) and
// robust (RTC_SCENE_FLAG_ROBUST; empty when not measured), in the same
// order on every thread count.
struct EmbreeCandidates {
  std::vector<EmbreeCandidate> variant[2];  // [0] plain, [1] robust
};

// What a cell measures of each variant: indices into its candidates, and the
// probe's Mrays/s of every candidate (an array of {device_config, query,
// probe_mrays_per_s}; empty when every form is measured).
struct FormChoice {
  std::vector<std::size_t> measured[2];
  Json probed[2] = {Json::array(), Json::array()};
};

// The probe's rays: [begin, end) ranges of `count` rays, about `wanted` in
// all, in four contiguous blocks centred in the set's four quarters (a
// block's rays stay as coherent as the set's), block sizes a multiple of 256
// where the set allows; the whole set when it has no more than `wanted`.
std::vector<std::pair<std::size_t, std::size_t>> probe_blocks(std::size_t count, std::size_t wanted);

// The probe: `one_thread`'s candidates on probe_blocks(goal.probe_rays),
// goal.probe_runs interleaved rounds, each candidate ranked by its fastest
// run; per variant the goal.probe_keep fastest candidates and the fastest
// rtcIntersect1 are measured.
FormChoice probe_forms(const RaySet& set, const EmbreeCandidates& one_thread, const GoalConfig& goal,
                       const Progress& progress);

// Every candidate measured.
FormChoice every_form(const EmbreeCandidates& candidates);

}  // namespace rtaccel::bench
