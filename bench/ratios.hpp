// Each structure's throughput relative to naive's and to Embree's on the
// same rays.
#pragma once

#include <vector>

#include "bench/bench.hpp"
#include "bench/ray_sets.hpp"

namespace rtaccel::bench {

// Adds speedup_over_naive and relative_to_embree (null where that structure
// did not run) to every entry of a scene's results, per ray kind and as
// geometric means over the kinds.
void add_ratios(Json& results, const std::vector<RaySet>& sets);

}  // namespace rtaccel::bench
