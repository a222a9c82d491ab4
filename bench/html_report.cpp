#include "bench/html_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "bench/animation.hpp"
#include "bench/animation_tables.hpp"
#include "bench/builder_run.hpp"
#include "bench/findings.hpp"
#include "bench/goal_tables.hpp"
#include "bench/number_format.hpp"
#include "bench/scene_tables.hpp"
#include "bench/svg_chart.hpp"
#include "bench/text_table.hpp"

namespace rtaccel::bench {

namespace {

std::string base64(const std::string& bytes) {
  static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned a = static_cast<unsigned char>(bytes[i]);
    const unsigned b = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0;
    const unsigned c = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
    const unsigned word = a << 16 | b << 8 | c;
    out += digits[word >> 18 & 63];
    out += digits[word >> 12 & 63];
    out += i + 1 < bytes.size() ? digits[word >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? digits[word & 63] : '=';
  }
  return out;
}

// A picture the run wrote, as an <img> with its bytes inline; empty if it
// cannot be read.
std::string embedded_png(const std::filesystem::path& out_dir, const Json& relative, const std::string& caption) {
  if (!relative.is_string()) return {};
  std::ifstream in(out_dir / relative.get<std::string>(), std::ios::binary);
  if (!in) return {};
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return "<figure><img alt=\"" + html_escape(caption) + "\" src=\"data:image/png;base64," + base64(bytes) +
         "\"><figcaption>" + html_escape(caption) + "</figcaption></figure>";
}

std::string html_table(const Table& table) {
  std::ostringstream out;
  out << "<table><tr>";
  for (const std::string& header : table.headers) out << "<th>" << html_escape(header) << "</th>";
  out << "</tr>";
  for (const auto& row : table.rows) {
    out << "<tr>";
    for (std::size_t c = 0; c < row.size(); ++c)
      out << (c < table.right.size() && table.right[c] ? "<td class=\"r\">" : "<td>") << html_escape(row[c])
          << "</td>";
    out << "</tr>";
  }
  out << "</table>";
  return out.str();
}

// Mrays/s per structure and ray kind, naive included (on a log scale).
std::string throughput_chart(const Json& scene, const std::vector<std::string>& kinds) {
  BarChart chart;
  chart.title = scene["name"].get<std::string>() + ": throughput per structure and ray kind";
  chart.y_label = "Mrays/s (log scale)";
  chart.log_scale = true;
  chart.groups = kinds;
  for (const Json& entry : scene["results"]) {
    chart.series.push_back(display_name(entry));
    chart.colours.push_back(series_colour(chart.colours.size()));
    std::vector<double> values;
    for (const std::string& kind : kinds)
      values.push_back(entry["rays"].contains(kind) ? number_or_zero(entry["rays"][kind]["mrays_per_s"]) : 0.0);
    chart.values.push_back(std::move(values));
  }
  return svg_bar_chart(chart);
}

// Build time against the geometric mean of the ray kinds' Mrays/s: one
// point per structure (naive left out: it has no build and no speed).
std::string build_against_trace_chart(const Json& scene, const std::vector<std::string>& kinds) {
  LineChart chart;
  chart.title = scene["name"].get<std::string>() + ": build time against trace speed (upper left is better)";
  chart.x_label = "build ms";
  chart.y_label = "Mrays/s, geometric mean over ray kinds";
  for (const Json& entry : scene["results"]) {
    if (entry["accel"] == "naive") continue;
    double log_sum = 0;
    int counted = 0;
    for (const std::string& kind : kinds) {
      const double rate = entry["rays"].contains(kind) ? number_or_zero(entry["rays"][kind]["mrays_per_s"]) : 0;
      if (rate > 0) log_sum += std::log(rate), ++counted;
    }
    if (counted == 0) continue;
    ChartSeries point;
    point.name = display_name(entry);
    point.colour = series_colour(chart.series.size() + 1);
    point.markers = true;
    point.x = {number_or_zero(entry["build_ms"])};
    point.y = {std::exp(log_sum / counted)};
    chart.series.push_back(std::move(point));
  }
  double x_max = 0, y_max = 0;
  for (const ChartSeries& series : chart.series) x_max = std::max(x_max, series.x[0]), y_max = std::max(y_max, series.y[0]);
  chart.x_min = 0, chart.x_max = x_max > 0 ? x_max * 1.1 : 1;
  chart.y_min = 0, chart.y_max = y_max > 0 ? y_max * 1.15 : 1;
  return svg_line_chart(chart);
}

// Bytes per triangle of rtaccel's structures beyond the mesh.
std::string bytes_chart(const Json& scene) {
  BarChart chart;
  chart.title = scene["name"].get<std::string>() + ": bytes per triangle (beyond the mesh)";
  chart.y_label = "bytes per triangle";
  chart.series = {"bytes per triangle"};
  chart.colours = {series_colour(0)};
  chart.values.resize(1);
  for (const Json& entry : scene["results"]) {
    if (entry["implementation"] != "rtaccel") continue;
    const Json& stats = entry["stats"];
    const double valid = stats.value("valid_triangles", 0.0);
    if (!(valid > 0)) continue;
    chart.groups.push_back(display_name(entry));
    chart.values[0].push_back((stats.value("total_bytes", 0.0) - stats.value("mesh_copy_bytes", 0.0)) / valid);
  }
  return svg_bar_chart(chart);
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
    "table{border-collapse:collapse;margin:1em 0;font-size:13px}"
    "th,td{border:1px solid #ccc;padding:3px 8px}th{background:#f0f0f0}td.r{text-align:right}"
    "figure{display:inline-block;margin:0.5em}img{image-rendering:pixelated;max-width:256px}"
    "svg{display:block;margin:1em 0}";

}  // namespace

std::string format_html_report(const Json& result, const std::filesystem::path& out_dir) {
  const std::vector<std::string> kinds = ray_kinds(result);
  const Json& machine = result["machine"];
  std::ostringstream out;
  out << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>rtaccel bench report</title><style>"
      << kStyle << "</style></head><body><h1>rtaccel bench report</h1>";
  out << "<p>Generated by <code>rtaccel bench</code> on " << html_escape(result["timestamp"].get<std::string>())
      << " on " << html_escape(machine["cpu_model"].get<std::string>()) << " ("
      << machine["logical_cpus"].get<unsigned>() << " logical CPUs, " << result["config"]["threads"].get<unsigned>()
      << " threads); every figure is also in <code>bench.json</code>.</p>";
  const std::vector<std::string> found = findings(result);
  if (!found.empty()) {
    out << "<h2>Findings</h2><ul>";
    for (std::string line : found) {
      // Findings are written for Markdown: **bold** scene names.
      for (std::size_t at = line.find("**"); at != std::string::npos; at = line.find("**")) line.erase(at, 2);
      out << "<li>" << html_escape(line) << "</li>";
    }
    out << "</ul>";
  }
  if (has_goal(result)) out << "<h2>Goal table: bvh8 against Embree at its best</h2>" << html_table(goal_table(result, false));

  // Contents, and an anchor per section.
  out << "<p>Sections:";
  for (std::size_t s = 0; s < result["scenes"].size(); ++s)
    out << " <a href=\"#scene-" << s << "\">" << html_escape(result["scenes"][s]["name"].get<std::string>()) << "</a>";
  if (result.contains("builders")) out << " <a href=\"#builders\">builders</a>";
  if (result.contains("animation")) out << " <a href=\"#animation\">animation</a>";
  out << "</p>";
  std::size_t scene_index = 0;
  for (const Json& scene : result["scenes"]) {
    out << "<h2 id=\"scene-" << scene_index++ << "\">" << html_escape(scene["spec"].get<std::string>()) << "</h2><p>"
        << html_escape(scene_heading(result, scene)) << ".</p>";
    out << throughput_chart(scene, kinds) << build_against_trace_chart(scene, kinds) << bytes_chart(scene);
    out << "<h3>Structures</h3>" << html_table(structure_table(scene));
    out << "<h3>Throughput (Mrays/s)</h3>" << html_table(rays_table(scene, kinds, true));
    out << "<h3>Pictures</h3>" << embedded_png(out_dir, scene.value("shaded_image", Json()), "shaded");
    for (const Json& entry : scene["results"])
      out << embedded_png(out_dir, entry.value("heatmap_image", Json()), display_name(entry) + " heat map");
  }
  if (result.contains("builders")) {
    out << "<h2 id=\"builders\">Builders</h2>";
    for (const Json& entry : result["builders"]) out << svg_line_chart(pareto_chart(entry));
  }
  if (result.contains("animation") && result["animation"].contains("motions")) {
    out << "<h2 id=\"animation\">Animation</h2>";
    for (const Json& motion : result["animation"]["motions"]) {
      out << svg_line_chart(motion_chart(motion)) << html_table(motion_table(motion));
    }
  }
  out << "</body></html>\n";
  return out.str();
}

}  // namespace rtaccel::bench
