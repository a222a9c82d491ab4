// The goal table's tables and lines, read from the scenes' "goal" in
// bench.json, for both the terminal and report.md.
#pragma once

#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/text_table.hpp"

namespace rtaccel::bench {

// True when some scene of the run has a goal table.
bool has_goal(const Json& result);

// One row per scene, ray kind and thread count: the structure's batch
// Mrays/s, Embree's best (Mrays/s, form and ISA) and the ratio, one ray per
// call against rtcIntersect1 and the ratio, and whether the cell meets the
// goal; against plain Embree, or (`robust`) against its robust mode.
Table goal_table(const Json& result, bool robust);

// Per scene: Embree's high-quality builds (ms per device, plain and robust)
// and the structure's own builds for the goal's other thread counts.
Table goal_builds_table(const Json& result);

// Per cell, Mrays/s of every Embree form and device tried (`robust`: of the
// robust scenes): the probe's rates on its subset, or the whole set's medians.
Table goal_forms_table(const Json& result, bool robust);

// The verdict (cells meeting the goal), how Embree's best was chosen, the
// forms a device lacks, and the agreement of every goal measurement with
// naive.
std::vector<std::string> goal_notes(const Json& result);

// The section as terminal text, and as report.md's Markdown.
std::string goal_text(const Json& result);
std::string goal_markdown(const Json& result);

}  // namespace rtaccel::bench
