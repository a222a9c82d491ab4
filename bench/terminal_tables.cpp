// format_table(): the terminal tables, one pair per scene.
#include <sstream>
#include <string>
#include <vector>

#include "bench/animation_tables.hpp"
#include "bench/builder_run.hpp"
#include "bench/bench.hpp"
#include "bench/goal_tables.hpp"
#include "bench/number_format.hpp"
#include "bench/scene_tables.hpp"

namespace rtaccel::bench {

std::string format_table(const Json& result) {
  const std::vector<std::string> kinds = ray_kinds(result);
  std::ostringstream out;
  const Json& machine = result["machine"];
  out << "rtaccel bench on " << machine["cpu_model"].get<std::string>() << ", " << result["config"]["threads"].get<unsigned>()
      << " threads, median of up to " << result["config"]["repeat"].get<unsigned>() << " runs\n";
  for (const Json& scene : result["scenes"]) {
    out << '\n' << scene_heading(result, scene) << '\n';
    out << structure_table(scene).text();
    out << '\n';
    out << "  Mrays/s:\n";
    out << rays_table(scene, kinds, false).text();
    for (const std::string& note : scene_notes(result, scene)) out << "  " << note << '\n';
  }
  out << "\nnodes/ray, tris/ray: boxes (grid: cells) visited and triangles tested per " << cost_kind(kinds)
      << " ray. x naive, x embree: throughput ratio, geometric mean over the ray kinds.\n";
  if (has_goal(result)) out << goal_text(result);
  if (result.contains("builders")) out << builders_text(result["builders"]);
  if (result.contains("animation")) out << animation_text(result["animation"]);
  out << "Total " << significant(number_or_zero(result["wall_s"])) << " s";
  if (result.contains("load_average") && result["load_average"]["start"].is_number()) {
    out << " (load average " << significant(number_or_zero(result["load_average"]["start"])) << " at the start, "
        << significant(number_or_zero(result["load_average"]["end"])) << " at the end)";
  }
  out << ".\n";
  return out.str();
}

}  // namespace rtaccel::bench
