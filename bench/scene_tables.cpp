#include "bench/scene_tables.hpp"

#include <cstdint>
#include <sstream>

#include "bench/number_format.hpp"

namespace rtaccel::bench {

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
  Table table{{"accel", "build ms", "Mtris/s", "nodes", "leaves", "depth", "MB", "B/tri", "SAH cost"},
              {false, true, true, true, true, true, true, true, true},
              {}};
  const double triangles = number_or_zero(scene["triangles"]);
  for (const Json& entry : scene["results"]) {
    const Json& stats = entry["stats"];
    const bool external = entry["implementation"] != "rtaccel";
    const bool has_nodes = !external && number_or_zero(stats["nodes"]) > 0;
    const bool grid = stats.contains("cells_per_axis");
    // The structure beyond the mesh: a compact structure's own copy of the
    // mesh (make_accelerator copies it) is the caller's arrays again.
    const double structure_bytes =
        external ? 0.0 : stats.value("total_bytes", 0.0) - stats.value("mesh_copy_bytes", 0.0);
    const double valid = external ? 0.0 : stats.value("valid_triangles", 0.0);
    table.rows.push_back({
        display_name(entry),
        significant(number_or_zero(entry["build_ms"])),
        number_or_zero(entry["build_ms"]) > 0 ? significant(triangles / number_or_zero(entry["build_ms"]) / 1e3) : "-",
        has_nodes ? with_commas(stats["nodes"].get<std::uint64_t>()) : "-",
        has_nodes ? with_commas(stats["leaves"].get<std::uint64_t>()) : "-",
        has_nodes && !grid ? std::to_string(stats["max_depth"].get<unsigned>()) : "-",
        external ? "-" : significant(structure_bytes / 1e6),
        external || valid == 0 ? "-" : significant(structure_bytes / valid),
        !external && number_or_zero(stats["sah_cost"]) > 0 ? significant(number_or_zero(stats["sah_cost"])) : "-",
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
    for (const std::string& kind : kinds) {
      row.push_back(significant(number_or_zero(entry["rays"][kind]["mrays_per_s"])));
    }
    if (!counted.empty()) {
      const Json& rays = entry["rays"][counted];
      if (rays.contains("cost")) {
        row.push_back(significant(number_or_zero(rays["cost"]["mean_nodes_visited"])));
        row.push_back(significant(number_or_zero(rays["cost"]["mean_triangles_tested"])));
      } else {
        row.insert(row.end(), {"-", "-"});
      }
    }
    if (per_kind_ratios) {
      for (const std::string& kind : kinds) row.push_back(ratio_text(entry["rays"][kind]["speedup_over_naive"]));
      for (const std::string& kind : kinds) row.push_back(ratio_text(entry["rays"][kind]["relative_to_embree"]));
    } else {
      row.push_back(ratio_text(entry["speedup_over_naive"]));
      row.push_back(ratio_text(entry["relative_to_embree"]));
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
                      significant(100.0 * number_or_zero(stats["empty_cell_fraction"])) + "% empty, " +
                      significant(number_or_zero(stats["references_per_triangle"])) + " references per triangle.");
    }
    if (entry.contains("device_configs_tried")) {
      std::string tried;
      for (const Json& attempt : entry["device_configs_tried"]) {
        if (!tried.empty()) tried += ", ";
        tried += attempt["device_config"].get<std::string>() + " ";
        tried += attempt.contains("error") ? "failed"
                                           : significant(number_or_zero(attempt["mrays_per_s_geomean"])) + " Mrays/s";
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

}  // namespace rtaccel::bench
