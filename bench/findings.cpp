#include "bench/findings.hpp"

#include <cstdint>

#include "bench/number_format.hpp"
#include "bench/scene_tables.hpp"
#include "bench/statistics.hpp"

namespace rtaccel::bench {
namespace {

const Json* find_entry(const Json& scene, const std::string& accel) {
  for (const Json& entry : scene["results"]) {
    if (entry["accel"] == accel) return &entry;
  }
  return nullptr;
}

// "2.10x faster (primary 2.3x, diffuse 1.9x, shadow 2.1x)" for a over b.
std::string throughput_comparison(const Json& a, const Json& b, const std::vector<std::string>& kinds) {
  std::vector<double> ratios;
  std::string detail;
  for (const std::string& kind : kinds) {
    const double ra = number_or_zero(a["rays"][kind]["mrays_per_s"]);
    const double rb = number_or_zero(b["rays"][kind]["mrays_per_s"]);
    if (!(ra > 0 && rb > 0)) continue;
    ratios.push_back(ra / rb);
    detail += (detail.empty() ? "" : ", ") + kind + " " + significant(ra / rb) + "x";
  }
  if (ratios.empty()) return "no throughput to compare";
  return significant(geometric_mean(ratios)) + "x the throughput (" + detail + ")";
}

}  // namespace

std::vector<std::string> findings(const Json& result) {
  const std::vector<std::string> kinds = ray_kinds(result);
  const std::string counted = cost_kind(kinds);
  std::vector<std::string> lines;
  for (const Json& scene : result["scenes"]) {
    const std::string name = scene["spec"].get<std::string>();
    const Json* sah = find_entry(scene, "bvh-sah");
    const Json* median = find_entry(scene, "bvh-median");
    const Json* grid = find_entry(scene, "grid");
    const Json* embree = find_entry(scene, "embree");
    if (sah != nullptr && median != nullptr) {
      std::string line = "**" + name + "** - bvh-sah vs bvh-median: " + throughput_comparison(*sah, *median, kinds);
      if (!counted.empty() && (*sah)["rays"][counted].contains("cost") && (*median)["rays"][counted].contains("cost")) {
        const double s = number_or_zero((*sah)["rays"][counted]["cost"]["mean_nodes_visited"]);
        const double m = number_or_zero((*median)["rays"][counted]["cost"]["mean_nodes_visited"]);
        const double st = number_or_zero((*sah)["rays"][counted]["cost"]["mean_triangles_tested"]);
        const double mt = number_or_zero((*median)["rays"][counted]["cost"]["mean_triangles_tested"]);
        line += "; per " + counted + " ray bvh-sah visits " + significant(s) + " nodes and tests " + significant(st) +
                " triangles, bvh-median " + significant(m) + " and " + significant(mt) + " (work ratio median/sah " +
                significant(s + st > 0 ? (m + mt) / (s + st) : 0) + "x)";
      }
      const double sn = number_or_zero((*sah)["stats"]["nodes"]);
      const double mn = number_or_zero((*median)["stats"]["nodes"]);
      line += "; tree nodes " + with_commas(std::uint64_t(sn)) + " vs " + with_commas(std::uint64_t(mn));
      const double ss = number_or_zero((*sah)["stats"]["sah_cost"]);
      const double ms = number_or_zero((*median)["stats"]["sah_cost"]);
      if (ss > 0 && ms > 0) line += ", SAH cost " + significant(ss) + " vs " + significant(ms);
      line += ".";
      lines.push_back(line);
    }
    if (grid != nullptr && sah != nullptr) {
      lines.push_back("**" + name + "** - grid vs bvh-sah: " + throughput_comparison(*grid, *sah, kinds) + ".");
    }
    if (embree != nullptr) {
      const Json* best = nullptr;
      for (const Json& entry : scene["results"]) {
        if (entry["implementation"] != "rtaccel" || !entry["relative_to_embree"].is_number()) continue;
        if (best == nullptr ||
            number_or_zero(entry["relative_to_embree"]) > number_or_zero((*best)["relative_to_embree"])) {
          best = &entry;
        }
      }
      if (best != nullptr) {
        lines.push_back("**" + name + "** - fastest rtaccel structure relative to Embree: " +
                        (*best)["accel"].get<std::string>() + " at " + throughput_comparison(*best, *embree, kinds) +
                        " of Embree's.");
      }
    }
  }
  return lines;
}

}  // namespace rtaccel::bench
