// The timed part of the bench: one structure tracing one ray set.
#pragma once

#include <cstddef>
#include <vector>

#include "bench/agreement.hpp"
#include "bench/bench.hpp"
#include "bench/ray_sets.hpp"

namespace rtaccel::bench {

// Traces one ray set (the sample when `sampled`), config.repeat times or
// until the next run would take the kind past config.max_seconds_per_kind;
// returns the kind's figures (runs, median, Mrays/s, hits) and records the
// answers on the sample rays.
Json trace_set(const Accelerator& accel, const RaySet& set, bool sampled, const BenchConfig& config,
               const std::vector<std::size_t>& sample_index, SampleAnswers& answers);

}  // namespace rtaccel::bench
