// report.html: the run as one self-contained page a person can look at.
// Charts are inline SVG (throughput per structure and ray kind, build time
// against trace speed, bytes per triangle, the builders' Pareto charts, the
// animation curves); the shaded pictures and heat maps are embedded as PNG
// data; nothing is fetched and no script runs.
#pragma once

#include <filesystem>
#include <string>

#include "bench/bench.hpp"

namespace rtaccel::bench {

// The page for a run_bench() result; its pictures are read from out_dir
// (where they were written), and left out where they cannot be read.
std::string format_html_report(const Json& result, const std::filesystem::path& out_dir);

}  // namespace rtaccel::bench
