// report.md's findings: the comparisons a reader looks for first, in words.
#pragma once

#include <string>
#include <vector>

#include "bench/bench.hpp"

namespace rtaccel::bench {

// Per scene, where the structures ran: bvh-sah against bvh-median
// (throughput, work per ray, tree size, SAH cost), the grid against bvh-sah,
// and the fastest rtaccel structure relative to Embree. Markdown lines.
std::vector<std::string> findings(const Json& result);

}  // namespace rtaccel::bench
