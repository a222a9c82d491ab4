// The animation section's tables and lines, read from bench.json's
// "animation", for both the terminal and report.md.
#pragma once

#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/text_table.hpp"

namespace rtaccel::bench {

// Per track of a motion: mean update ms, mean Mrays/s, the mean Mrays/s of
// the first and the last tenth of the frames, rebuilds, the largest SAH growth, and the agreement with
// naive on the checked frames.
Table motion_table(const Json& motion);

// Per max_sah_growth: rebuilds, update, trace and total ms for the motion's
// ray budget; the refit-only and rebuild rows last.
Table threshold_rows(const Json& motion);

// "Best max_sah_growth for twist: 1.25 (...)": the threshold the motion's
// measurement supports, at its budget and at 1/16, 1/4 and 4 times it.
std::string threshold_verdict(const Json& motion);

// Per implementation: build, update and top-level ms, Mrays/s per kind, bytes.
Table forest_table(const Json& forest);

// "10,000 instances of 3 meshes (216,336 triangles in memory, 720M seen)...",
// and the agreement with Embree.
std::vector<std::string> forest_notes(const Json& forest);

// The whole section as terminal text, and as report.md's Markdown.
std::string animation_text(const Json& animation);
std::string animation_markdown(const Json& animation);

}  // namespace rtaccel::bench
