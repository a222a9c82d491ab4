// The builders section (`rtaccel bench --builders`): per scene, the wide
// BVH's builders (binned SAH, Morton) and Embree's three build qualities,
// each built on 1 and 2 threads (or --builders-threads), with bytes per
// triangle and the trace time per ray of one ray kind, and a Pareto chart
// of build time against trace time. See docs/bench.md, "Builders".
#pragma once

#include <filesystem>

#include "bench/bench.hpp"
#include "bench/line_chart.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::bench {

// The scene's entry of bench.json's "builders", traced on trace_threads;
// draws images_dir/builders-NAME.png unless images_dir is empty. Throws
// InvalidOptions for an empty config.builders.threads or repeat 0.
Json run_builders(const std::string& name, const TriangleMesh& mesh, const BenchConfig& config,
                  unsigned trace_threads, const std::filesystem::path& images_dir);

// The section as terminal text, and as report.md's Markdown.
std::string builders_text(const Json& builders);
// A scene's entry as a chart: build time against trace time per contender.
LineChart pareto_chart(const Json& entry);
std::string builders_markdown(const Json& builders);

}  // namespace rtaccel::bench
