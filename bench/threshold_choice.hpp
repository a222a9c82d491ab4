// Which RebuildPolicy::max_sah_growth a motion's measurement supports.
//
// Each threshold ran as its own track over the same frames (motion_run.hpp),
// so its cost is measured, not simulated: the update time it spent (refits
// and the rebuilds it asked for) plus the time its structures would take for
// a fixed budget of rays per frame at the Mrays/s it reached on that frame.
// A small budget favours refitting (updates dominate), a large one
// rebuilding (tracing dominates); the table is for config.ray_budget and the
// best threshold is also given for 1/16, 1/4 and 4 times that budget.
#pragma once

#include <vector>

#include "bench/bench.hpp"

namespace rtaccel::bench {

// The motion's "thresholds" entry: rows per threshold (max_sah_growth,
// track, rebuilds, update_ms, trace_ms, total_ms), then the refit-only and
// rebuild-every-frame tracks as reference rows (no max_sah_growth), the best
// threshold at ray_budget and best_by_budget.
Json threshold_table(const Json& motion, const std::vector<double>& thresholds, double ray_budget);

}  // namespace rtaccel::bench
