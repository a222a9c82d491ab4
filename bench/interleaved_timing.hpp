// Several tracers timed on the same rays in rounds, each tracer once per
// round, so that a slow spell of this shared machine falls on all of them
// alike rather than on whichever ran then. The goal table's timing loop.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "bench/agreement.hpp"
#include "bench/bench.hpp"

namespace rtaccel::bench {

struct TimedRuns {
  std::vector<double> times_ms;  // one per run, in the order run
  std::size_t hits = 0;          // rays that hit (closest) or are occluded (any), first run
  SampleAnswers answers;         // the first run's answers on the sample rays
};

// Up to `rounds` rounds; round r starts with tracer r mod n and goes round,
// so no tracer always runs first. A tracer sits out the remaining rounds
// once its runs so far plus its last run would exceed budget_ms (the rule
// trace_set applies to one tracer; at least one run each). `closest`: the
// closest-hit query, else any hit. Answers are taken at sample_index.
std::vector<TimedRuns> time_interleaved(std::span<const Accelerator* const> tracers, std::span<const Ray> rays,
                                        bool closest, unsigned rounds, double budget_ms,
                                        std::span<const std::size_t> sample_index);

// Mrays/s at the median run; 0 without runs.
double median_mrays_per_s(const TimedRuns& runs, std::size_t rays);
// Mrays/s at the fastest run; 0 without runs.
double best_mrays_per_s(const TimedRuns& runs, std::size_t rays);

}  // namespace rtaccel::bench
