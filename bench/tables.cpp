// The terminal tables and report.md, both rendered from run_bench()'s JSON.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench.hpp"

namespace rtaccel::bench {
namespace {

// ---- number formatting -------------------------------------------------------

std::string printf_string(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string with_commas(std::uint64_t value) {
  const std::string digits = std::to_string(value);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i != 0 && (digits.size() - i) % 3 == 0) out.push_back(',');
    out.push_back(digits[i]);
  }
  return out;
}

// Three significant figures or so.
std::string significant(double value) {
  if (!std::isfinite(value)) return "-";
  const double magnitude = std::fabs(value);
  if (magnitude == 0) return "0";
  if (magnitude < 0.001) return printf_string("%.2g", value);
  if (magnitude < 0.01) return printf_string("%.4f", value);
  if (magnitude < 0.1) return printf_string("%.3f", value);
  if (magnitude < 10) return printf_string("%.2f", value);
  if (magnitude < 100) return printf_string("%.1f", value);
  return with_commas(std::uint64_t(std::llround(value)));
}

std::string ratio(const Json& value) {
  if (!value.is_number()) return "-";
  return significant(value.get<double>()) + "x";
}

double number(const Json& value, double fallback = 0.0) { return value.is_number() ? value.get<double>() : fallback; }

// ---- a table that prints as aligned text or as Markdown -----------------------

// Markdown would read "naive*" as the start of emphasis; images are left alone.
std::string markdown_escape(const std::string& text) {
  if (text.rfind("![", 0) == 0) return text;
  std::string out;
  for (char c : text) {
    if (c == '*' || c == '|' || c == '_') out.push_back('\\');
    out.push_back(c);
  }
  return out;
}

struct Table {
  std::vector<std::string> headers;
  std::vector<bool> right;  // right-aligned columns
  std::vector<std::vector<std::string>> rows;

  std::string text() const {
    std::vector<std::size_t> widths(headers.size());
    for (std::size_t c = 0; c < headers.size(); ++c) widths[c] = headers[c].size();
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
    }
    std::ostringstream out;
    auto line = [&](const std::vector<std::string>& cells) {
      std::string text;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const std::string pad(widths[c] - cells[c].size(), ' ');
        if (c != 0) text += "  ";
        text += right[c] ? pad + cells[c] : cells[c] + pad;
      }
      while (!text.empty() && text.back() == ' ') text.pop_back();
      out << "  " << text << '\n';
    };
    line(headers);
    std::vector<std::string> rule;
    for (std::size_t w : widths) rule.emplace_back(w, '-');
    line(rule);
    for (const auto& row : rows) line(row);
    return out.str();
  }

  std::string markdown() const {
    std::ostringstream out;
    out << '|';
    for (const std::string& h : headers) out << ' ' << h << " |";
    out << "\n|";
    for (std::size_t c = 0; c < headers.size(); ++c) out << (right[c] ? "---:|" : "---|");
    out << '\n';
    for (const auto& row : rows) {
      out << '|';
      for (const std::string& cell : row) out << ' ' << markdown_escape(cell) << " |";
      out << '\n';
    }
    return out.str();
  }
};

std::vector<std::string> ray_kinds(const Json& result) {
  std::vector<std::string> kinds;
  for (const Json& kind : result["config"]["ray_kinds"]) kinds.push_back(kind.get<std::string>());
  return kinds;
}

std::string display_name(const Json& entry) {
  std::string name = entry["accel"].get<std::string>();
  if (entry["sampled"].get<bool>()) name += "*";
  if (entry.contains("device_config")) name += " (" + entry["device_config"].get<std::string>() + ")";
  return name;
}

// The closest-hit kind whose per-ray work the tables show: primary when run.
std::string cost_kind(const std::vector<std::string>& kinds) {
  for (const std::string& kind : kinds) {
    if (kind == "primary") return kind;
  }
  for (const std::string& kind : kinds) {
    if (kind != "shadow") return kind;
  }
  return {};
}

Table structure_table(const Json& scene) {
  Table table{{"accel", "build ms", "nodes", "leaves", "depth", "MB", "B/tri", "SAH cost"},
              {false, true, true, true, true, true, true, true},
              {}};
  for (const Json& entry : scene["results"]) {
    const Json& stats = entry["stats"];
    const bool external = entry["implementation"] != "rtaccel";
    const bool has_nodes = !external && number(stats["nodes"]) > 0;
    const bool grid = stats.contains("cells_per_axis");
    table.rows.push_back({
        display_name(entry),
        significant(number(entry["build_ms"])),
        has_nodes ? with_commas(stats["nodes"].get<std::uint64_t>()) : "-",
        has_nodes ? with_commas(stats["leaves"].get<std::uint64_t>()) : "-",
        has_nodes && !grid ? std::to_string(stats["max_depth"].get<unsigned>()) : "-",
        external ? "-" : significant(number(stats["total_bytes"]) / 1e6),
        external ? "-" : significant(number(stats["bytes_per_triangle"])),
        !external && number(stats["sah_cost"]) > 0 ? significant(number(stats["sah_cost"])) : "-",
    });
  }
  return table;
}

Table rays_table(const Json& scene, const std::vector<std::string>& kinds, bool per_kind_ratios) {
  Table table;
  table.headers.push_back("accel");
  table.right.push_back(false);
  for (const std::string& kind : kinds) {
    table.headers.push_back(kind);
    table.right.push_back(true);
  }
  const std::string counted = cost_kind(kinds);
  if (!counted.empty()) {
    table.headers.insert(table.headers.end(), {"nodes/ray", "tris/ray"});
    table.right.insert(table.right.end(), {true, true});
  }
  if (per_kind_ratios) {
    for (const std::string& kind : kinds) {
      table.headers.push_back("x naive " + kind);
      table.right.push_back(true);
    }
    for (const std::string& kind : kinds) {
      table.headers.push_back("x embree " + kind);
      table.right.push_back(true);
    }
  } else {
    table.headers.insert(table.headers.end(), {"x naive", "x embree"});
    table.right.insert(table.right.end(), {true, true});
  }
  for (const Json& entry : scene["results"]) {
    std::vector<std::string> row{display_name(entry)};
    for (const std::string& kind : kinds) row.push_back(significant(number(entry["rays"][kind]["mrays_per_s"])));
    if (!counted.empty()) {
      const Json& rays = entry["rays"][counted];
      if (rays.contains("cost")) {
        row.push_back(significant(number(rays["cost"]["mean_nodes_visited"])));
        row.push_back(significant(number(rays["cost"]["mean_triangles_tested"])));
      } else {
        row.insert(row.end(), {"-", "-"});
      }
    }
    if (per_kind_ratios) {
      for (const std::string& kind : kinds) row.push_back(ratio(entry["rays"][kind]["speedup_over_naive"]));
      for (const std::string& kind : kinds) row.push_back(ratio(entry["rays"][kind]["relative_to_embree"]));
    } else {
      row.push_back(ratio(entry["speedup_over_naive"]));
      row.push_back(ratio(entry["relative_to_embree"]));
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string scene_heading(const Json& result, const Json& scene) {
  std::ostringstream out;
  out << scene["spec"].get<std::string>() << ": " << with_commas(scene["triangles"].get<std::uint64_t>())
      << " triangles, " << with_commas(scene["rays_per_kind"].get<std::uint64_t>()) << " rays per kind, "
      << result["config"]["threads"].get<unsigned>() << " threads";
  return out.str();
}

std::vector<std::string> scene_notes(const Json& result, const Json& scene) {
  std::vector<std::string> notes;
  for (const Json& entry : scene["results"]) {
    if (entry["sampled"].get<bool>()) {
      notes.push_back("* " + entry["accel"].get<std::string>() + " traced " +
                      with_commas(scene["sample_rays"].get<std::uint64_t>()) +
                      " evenly spaced rays of each set; its rate is per ray, so its time scales "
                      "linearly to the full set.");
    }
    const Json& stats = entry["stats"];
    if (stats.contains("cells_per_axis")) {
      const Json& cells = stats["cells_per_axis"];
      notes.push_back(entry["accel"].get<std::string>() + ": nodes = cells (" + std::to_string(cells[0].get<int>()) +
                      "x" + std::to_string(cells[1].get<int>()) + "x" + std::to_string(cells[2].get<int>()) +
                      "), leaves = non-empty cells, " +
                      significant(100.0 * number(stats["empty_cell_fraction"])) + "% empty, " +
                      significant(number(stats["references_per_triangle"])) + " references per triangle.");
    }
    if (entry.contains("device_configs_tried")) {
      std::string tried;
      for (const Json& attempt : entry["device_configs_tried"]) {
        if (!tried.empty()) tried += ", ";
        tried += attempt["device_config"].get<std::string>() + " ";
        tried += attempt.contains("error") ? "failed"
                                           : significant(number(attempt["mrays_per_s_geomean"])) + " Mrays/s";
      }
      notes.push_back("embree: Embree " + result["machine"]["embree_version"].get<std::string>() + ", build quality " +
                      entry["build_quality"].get<std::string>() +
                      ", the faster device config shown (geometric mean over kinds: " + tried + ").");
    }
  }
  // Agreement with naive on the sample rays.
  std::vector<std::string> disagreements;
  bool compared = false;
  for (const Json& entry : scene["results"]) {
    if (entry["sampled"].get<bool>()) continue;
    for (const auto& [kind, rays] : entry["rays"].items()) {
      if (!rays["sample_hit_mismatches"].is_number()) continue;
      compared = true;
      const auto hit = rays["sample_hit_mismatches"].get<std::uint64_t>();
      const auto prim = rays["sample_prim_mismatches"].get<std::uint64_t>();
      if (hit + prim > 0) {
        disagreements.push_back(entry["accel"].get<std::string>() + " " + kind + ": " + std::to_string(hit) +
                                " hit/miss, " + std::to_string(prim) + " triangle");
      }
    }
  }
  if (compared) {
    if (disagreements.empty()) {
      notes.push_back("All structures agree with naive on every sample ray (hit or miss, and the triangle hit).");
    } else {
      std::string list;
      for (const std::string& d : disagreements) list += (list.empty() ? "" : "; ") + d;
      notes.push_back("Disagreements with naive on the sample rays: " + list + ".");
    }
  }
  return notes;
}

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
    const double ra = number(a["rays"][kind]["mrays_per_s"]), rb = number(b["rays"][kind]["mrays_per_s"]);
    if (!(ra > 0 && rb > 0)) continue;
    ratios.push_back(ra / rb);
    detail += (detail.empty() ? "" : ", ") + kind + " " + significant(ra / rb) + "x";
  }
  if (ratios.empty()) return "no throughput to compare";
  double log_sum = 0;
  for (double r : ratios) log_sum += std::log(r);
  const double mean = std::exp(log_sum / double(ratios.size()));
  return significant(mean) + "x the throughput (" + detail + ")";
}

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
        const double s = number((*sah)["rays"][counted]["cost"]["mean_nodes_visited"]);
        const double m = number((*median)["rays"][counted]["cost"]["mean_nodes_visited"]);
        const double st = number((*sah)["rays"][counted]["cost"]["mean_triangles_tested"]);
        const double mt = number((*median)["rays"][counted]["cost"]["mean_triangles_tested"]);
        line += "; per " + counted + " ray bvh-sah visits " + significant(s) + " nodes and tests " + significant(st) +
                " triangles, bvh-median " + significant(m) + " and " + significant(mt) + " (work ratio median/sah " +
                significant(s + st > 0 ? (m + mt) / (s + st) : 0) + "x)";
      }
      const double sn = number((*sah)["stats"]["nodes"]), mn = number((*median)["stats"]["nodes"]);
      line += "; tree nodes " + with_commas(std::uint64_t(sn)) + " vs " + with_commas(std::uint64_t(mn));
      const double ss = number((*sah)["stats"]["sah_cost"]), ms = number((*median)["stats"]["sah_cost"]);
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
        if (best == nullptr || number(entry["relative_to_embree"]) > number((*best)["relative_to_embree"])) best = &entry;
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

}  // namespace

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
  out << "Total " << significant(number(result["wall_s"])) << " s.\n";
  return out.str();
}

std::string format_report(const Json& result) {
  const std::vector<std::string> kinds = ray_kinds(result);
  const Json& machine = result["machine"];
  const Json& config = result["config"];
  std::ostringstream out;
  out << "# rtaccel bench report\n\n";
  out << "Generated by `rtaccel bench` on " << result["timestamp"].get<std::string>()
      << ". Every figure is also in `bench.json`.\n\n";
  Table setup{{"", ""}, {false, false}, {}};
  setup.rows.push_back({"CPU", machine["cpu_model"].get<std::string>()});
  setup.rows.push_back({"logical CPUs", std::to_string(machine["logical_cpus"].get<unsigned>())});
  setup.rows.push_back({"threads", std::to_string(config["threads"].get<unsigned>())});
  setup.rows.push_back({"compiler", machine["compiler"].get<std::string>()});
  setup.rows.push_back({"build", machine["build_type"].get<std::string>() + ", flags `" +
                                     machine["cxx_flags"].get<std::string>() + "`"});
  if (machine["embree_version"].is_string()) setup.rows.push_back({"Embree", machine["embree_version"].get<std::string>()});
  setup.rows.push_back({"rays", std::to_string(config["width"].get<unsigned>()) + " x " +
                                    std::to_string(config["height"].get<unsigned>()) + " per kind"});
  setup.rows.push_back({"timing", "median of up to " + std::to_string(config["repeat"].get<unsigned>()) +
                                      " runs per ray kind"});
  setup.rows.push_back({"wall time", significant(number(result["wall_s"])) + " s"});
  setup.headers = {"machine", "value"};
  out << setup.markdown() << '\n';

  const std::vector<std::string> found = findings(result);
  if (!found.empty()) {
    out << "## Findings\n\n";
    for (const std::string& line : found) out << "- " << line << '\n';
    out << '\n';
  }

  for (const Json& scene : result["scenes"]) {
    out << "## " << scene["spec"].get<std::string>() << "\n\n";
    out << scene_heading(result, scene) << ".\n\n";
    out << "### Structures\n\n" << structure_table(scene).markdown() << '\n';
    out << "### Throughput (Mrays/s) and ratios per ray kind\n\n" << rays_table(scene, kinds, true).markdown() << '\n';

    // Per-ray work for every closest-hit kind.
    Table costs{{"accel"}, {false}, {}};
    std::vector<std::string> counted;
    for (const std::string& kind : kinds) {
      if (kind == "shadow") continue;
      counted.push_back(kind);
      costs.headers.insert(costs.headers.end(), {kind + " nodes", kind + " tris", kind + " p99 cost"});
      costs.right.insert(costs.right.end(), {true, true, true});
    }
    if (!counted.empty()) {
      for (const Json& entry : scene["results"]) {
        if (entry["implementation"] != "rtaccel") continue;
        std::vector<std::string> row{display_name(entry)};
        for (const std::string& kind : counted) {
          const Json& cost = entry["rays"][kind]["cost"];
          row.push_back(significant(number(cost["mean_nodes_visited"])));
          row.push_back(significant(number(cost["mean_triangles_tested"])));
          row.push_back(significant(number(cost["p99_cost"])));
        }
        costs.rows.push_back(std::move(row));
      }
      out << "### Work per ray (intersect_counting, closest hit)\n\n" << costs.markdown() << '\n';
    }
    for (const std::string& note : scene_notes(result, scene)) out << markdown_escape(note) << "\n\n";

    if (scene.contains("shaded_image")) {
      out << "### Pictures\n\n";
      out << "Heat maps: nodes visited plus triangles tested per primary ray, one colour scale for the whole scene "
             "(0 to " << significant(number(scene["heatmap_scale"]["max_cost"]))
          << ", the 99th percentile over all its structures; brighter is more work).\n\n";
      Table pictures{{"shaded"}, {false}, {}};
      std::vector<std::string> row{"![" + scene["spec"].get<std::string>() + " shaded](" +
                                   scene["shaded_image"].get<std::string>() + ")"};
      for (const Json& entry : scene["results"]) {
        if (!entry.contains("heatmap_image")) continue;
        pictures.headers.push_back(entry["accel"].get<std::string>());
        pictures.right.push_back(false);
        row.push_back("![" + entry["accel"].get<std::string>() + " heat map](" +
                      entry["heatmap_image"].get<std::string>() + ")");
      }
      pictures.rows.push_back(row);
      out << pictures.markdown() << '\n';
    }
  }
  out << "nodes/ray, tris/ray: boxes (grid: cells) visited and triangles tested per ray, from each structure's "
         "counting traversal (run once, untimed). x naive: throughput over naive's; x embree: throughput relative to "
         "Embree's on the same rays and threads.\n";
  return out.str();
}

}  // namespace rtaccel::bench
