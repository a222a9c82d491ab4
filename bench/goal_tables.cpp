#include "bench/goal_tables.hpp"

#include <algorithm>
#include <cstdint>
#include <set>
#include <sstream>

#include "bench/embree_tracer.hpp"
#include "bench/number_format.hpp"

namespace rtaccel::bench {
namespace {

const Json& goal_config(const Json& result) { return result["config"]["goal"]; }

// "isa=avx2" -> "avx2"; "default" stays.
std::string isa_name(const std::string& device_config) {
  const std::string prefix = "isa=";
  return device_config.rfind(prefix, 0) == 0 ? device_config.substr(prefix.size()) : device_config;
}

// "packet8 avx2": a measurement's form and device.
std::string form_name(const Json& measurement) {
  if (!measurement.is_object()) return "-";
  return measurement["query"].get<std::string>() + " " + isa_name(measurement["device_config"].get<std::string>());
}

std::string rate_text(const Json& measurement) {
  return measurement.is_object() ? significant(number_or_zero(measurement["mrays_per_s"])) : "-";
}

bool meets(const Json& ratio, double target) { return ratio.is_number() && ratio.get<double>() >= target; }

// "met", or which of the two ratios falls short of its target.
std::string verdict(const Json& cell, const std::string& prefix, const Json& goal) {
  const bool batch = meets(cell[prefix + "batch_ratio"], goal["batch_target"].get<double>());
  const bool single = meets(cell[prefix + "single_ratio"], goal["single_target"].get<double>());
  if (batch && single) return "met";
  if (!batch && !single) return "short: both";
  return batch ? "short: 1-ray" : "short: batch";
}

// Every cell of every scene that has a goal, with its scene.
template <class Visit>
void for_each_cell(const Json& result, Visit&& visit) {
  for (const Json& scene : result["scenes"]) {
    if (!scene.contains("goal")) continue;
    for (const Json& cell : scene["goal"]["cells"]) visit(scene, cell);
  }
}

// The devices that ran, in the order of the first scene that built them.
std::vector<std::string> device_configs(const Json& result) {
  std::vector<std::string> devices;
  for (const Json& scene : result["scenes"]) {
    if (!scene.contains("goal")) continue;
    for (const Json& build : scene["goal"]["embree_builds"]) {
      const std::string device = build["device_config"].get<std::string>();
      if (std::find(devices.begin(), devices.end(), device) == devices.end()) devices.push_back(device);
    }
  }
  return devices;
}

}  // namespace

bool has_goal(const Json& result) {
  for (const Json& scene : result["scenes"]) {
    if (scene.contains("goal")) return true;
  }
  return false;
}

Table goal_table(const Json& result, bool robust) {
  const std::string accel = goal_config(result)["accel"].get<std::string>();
  const std::string embree = robust ? "robust " : "embree ";
  Table table{{"scene", "rays", "threads", accel + " batch", embree + "best", "best form", "x best", accel + " 1-ray",
               embree + "rtcIntersect1", "x 1-ray", "goal"},
              {false, false, true, true, true, false, true, true, true, true, false},
              {}};
  const std::string prefix = robust ? "robust_" : "";
  for_each_cell(result, [&](const Json& scene, const Json& cell) {
    const Json& variant = cell[robust ? "embree_robust" : "embree"];
    if (!variant.is_object()) return;
    table.rows.push_back({
        scene["name"].get<std::string>(),
        cell["kind"].get<std::string>(),
        std::to_string(cell["threads"].get<unsigned>()),
        rate_text(cell["accel"]["batch"]),
        rate_text(variant["best"]),
        form_name(variant["best"]),
        ratio_text(cell[prefix + "batch_ratio"]),
        rate_text(cell["accel"]["single"]),
        rate_text(variant["single"]),
        ratio_text(cell[prefix + "single_ratio"]),
        verdict(cell, prefix, goal_config(result)),
    });
  });
  return table;
}

Table goal_builds_table(const Json& result) {
  const std::vector<std::string> devices = device_configs(result);
  const std::string accel = goal_config(result)["accel"].get<std::string>();
  Table table{{"scene"}, {false}, {}};
  for (const char* mode : {"", "robust "}) {
    for (const std::string& device : devices) {
      table.headers.push_back(std::string("embree ") + mode + isa_name(device) + " ms");
      table.right.push_back(true);
    }
  }
  table.headers.push_back(accel + " builds ms");
  table.right.push_back(false);
  for (const Json& scene : result["scenes"]) {
    if (!scene.contains("goal")) continue;
    const Json& goal = scene["goal"];
    std::vector<std::string> row{scene["name"].get<std::string>()};
    for (bool robust : {false, true}) {
      for (const std::string& device : devices) {
        std::string cell = "-";
        for (const Json& build : goal["embree_builds"]) {
          if (build["robust"].get<bool>() != robust || build["device_config"] != device) continue;
          cell = build.contains("error") ? "failed" : significant(number_or_zero(build["build_ms"]));
        }
        row.push_back(cell);
      }
    }
    std::string own;
    for (const Json& build : goal["accel_builds"]) {
      if (!own.empty()) own += ", ";
      const unsigned threads = build["threads"].get<unsigned>();
      own += significant(number_or_zero(build["build_ms"])) + " (" + std::to_string(threads) +
             (threads == 1 ? " thread)" : " threads)");
    }
    row.push_back(own.empty() ? "the run's" : own);
    table.rows.push_back(std::move(row));
  }
  return table;
}

Table goal_forms_table(const Json& result, bool robust) {
  const std::vector<std::string> devices = device_configs(result);
  const bool probed = goal_config(result)["embree_forms"] == "probe";
  const char* rate_key = probed ? "probe_mrays_per_s" : "mrays_per_s";
  Table table{{"scene", "rays", "threads"}, {false, false, true}, {}};
  for (const std::string& device : devices) {
    for (EmbreeQuery query : all_embree_queries()) {
      table.headers.push_back(std::string(to_string(query)) + " " + isa_name(device));
      table.right.push_back(true);
    }
  }
  for_each_cell(result, [&](const Json& scene, const Json& cell) {
    const Json& variant = cell[robust ? "embree_robust" : "embree"];
    if (!variant.is_object()) return;
    std::vector<std::string> row{scene["name"].get<std::string>(), cell["kind"].get<std::string>(),
                                 std::to_string(cell["threads"].get<unsigned>())};
    for (const std::string& device : devices) {
      for (EmbreeQuery query : all_embree_queries()) {
        std::string text = "-";
        for (const Json& form : variant["forms"]) {
          if (form["device_config"] == device && form["query"] == to_string(query)) {
            text = significant(number_or_zero(form[rate_key]));
          }
        }
        row.push_back(text);
      }
    }
    table.rows.push_back(std::move(row));
  });
  return table;
}

std::vector<std::string> goal_notes(const Json& result) {
  const Json& goal = goal_config(result);
  const std::string accel = goal["accel"].get<std::string>();
  std::vector<std::string> notes;

  std::size_t cells = 0, met = 0, robust_cells = 0, robust_met = 0;
  for_each_cell(result, [&](const Json&, const Json& cell) {
    ++cells;
    met += verdict(cell, "", goal) == "met";
    if (cell["embree_robust"].is_object()) {
      ++robust_cells;
      robust_met += verdict(cell, "robust_", goal) == "met";
    }
  });
  std::ostringstream verdict_line;
  verdict_line << "Goal: " << accel << "'s batch >= " << significant(goal["batch_target"].get<double>())
               << "x Embree's best and one ray per call >= " << significant(goal["single_target"].get<double>())
               << "x rtcIntersect1: met on " << met << " of " << cells << " cells";
  if (robust_cells > 0) verdict_line << " (against robust Embree: " << robust_met << " of " << robust_cells << ")";
  verdict_line << ".";
  notes.push_back(verdict_line.str());

  std::ostringstream how;
  how << "Embree: build quality " << goal["embree_build_quality"].get<std::string>() << ", devices";
  for (const std::string& device : device_configs(result)) how << ' ' << device;
  how << (goal["embree_robust"].get<bool>() ? ", plain and RTC_SCENE_FLAG_ROBUST" : "") << "; its best per cell is "
      << "the fastest of every query form each device runs natively";
  if (goal["embree_forms"] == "probe") {
    how << ", chosen by a probe (" << with_commas(goal["probe_rays"].get<std::uint64_t>())
        << " rays in 4 contiguous blocks, one thread, the fastest of " << goal["probe_runs"].get<unsigned>()
        << " interleaved runs per form; --embree-forms all measures every form on the whole set instead); only the "
           "probe's " << goal["probe_keep"].get<unsigned>() << " fastest and the fastest rtcIntersect1 run on the "
           "whole set";
  } else {
    how << ", every form measured on the whole set";
  }
  how << ". Figures: Mrays/s at the median of up to " << goal["repeat"].get<unsigned>()
      << " interleaved runs on the whole set, the same for every contender. 1-ray: " << accel
      << "'s batch query called once per ray, the rays split over the threads as Embree's.";
  notes.push_back(how.str());

  std::set<std::string> lacking;
  for (const Json& scene : result["scenes"]) {
    if (!scene.contains("goal")) continue;
    for (const Json& build : scene["goal"]["embree_builds"]) {
      if (!build.contains("lacks")) continue;
      for (const Json& query : build["lacks"]) {
        lacking.insert(build["device_config"].get<std::string>() + " lacks native " + query.get<std::string>());
      }
    }
  }
  if (!lacking.empty()) {
    std::string list;
    for (const std::string& item : lacking) list += (list.empty() ? "" : "; ") + item;
    notes.push_back("Not measured (rtcGetDeviceProperty says the device has no native form): " + list + ".");
  }

  std::vector<std::string> disagreements;
  bool compared = false;
  const auto check = [&](const Json& scene, const Json& cell, const Json& measurement, const std::string& who) {
    if (!measurement.is_object() || !measurement["sample_hit_mismatches"].is_number()) return;
    compared = true;
    const auto hit = measurement["sample_hit_mismatches"].get<std::uint64_t>();
    const auto prim = measurement["sample_prim_mismatches"].get<std::uint64_t>();
    if (hit + prim == 0) return;
    disagreements.push_back(scene["name"].get<std::string>() + " " + cell["kind"].get<std::string>() + " " +
                            std::to_string(cell["threads"].get<unsigned>()) + " threads " + who + ": " +
                            std::to_string(hit) + " hit/miss, " + std::to_string(prim) + " triangle");
  };
  for_each_cell(result, [&](const Json& scene, const Json& cell) {
    check(scene, cell, cell["accel"]["batch"], accel + " batch");
    check(scene, cell, cell["accel"]["single"], accel + " 1-ray");
    for (const char* variant : {"embree", "embree_robust"}) {
      if (!cell[variant].is_object()) continue;
      const std::string name = std::string(variant) == "embree" ? "embree " : "robust embree ";
      for (const Json& measured : cell[variant]["measured"]) check(scene, cell, measured, name + form_name(measured));
    }
  });
  if (compared) {
    if (disagreements.empty()) {
      notes.push_back("Every goal measurement agrees with naive on every sample ray.");
    } else {
      std::string list;
      for (const std::string& d : disagreements) list += (list.empty() ? "" : "; ") + d;
      notes.push_back("Goal measurements that differ from naive on the sample rays: " + list + ".");
    }
  }
  return notes;
}

std::string goal_text(const Json& result) {
  std::ostringstream out;
  const std::string accel = goal_config(result)["accel"].get<std::string>();
  out << "\ngoal table (" << accel << " against Embree at its best), Mrays/s:\n" << goal_table(result, false).text();
  if (goal_config(result)["embree_robust"].get<bool>()) {
    out << "\ngoal table against Embree's robust mode (RTC_SCENE_FLAG_ROBUST), Mrays/s:\n"
        << goal_table(result, true).text();
  }
  for (const std::string& note : goal_notes(result)) out << "  " << note << '\n';
  return out.str();
}

std::string goal_markdown(const Json& result) {
  std::ostringstream out;
  out << "## Goal table\n\n";
  out << "Mrays/s per scene, ray kind and thread count; x best: " << goal_config(result)["accel"].get<std::string>()
      << "'s batch over Embree's best, x 1-ray: one ray per call over rtcIntersect1 (see docs/bench.md, \"Goal "
         "table\").\n\n";
  out << goal_table(result, false).markdown() << '\n';
  if (goal_config(result)["embree_robust"].get<bool>()) {
    out << "Against Embree's robust mode (RTC_SCENE_FLAG_ROBUST):\n\n" << goal_table(result, true).markdown() << '\n';
  }
  for (const std::string& note : goal_notes(result)) out << markdown_escape(note) << "\n\n";
  const bool probed = goal_config(result)["embree_forms"] == "probe";
  out << "### Embree's forms\n\n"
      << (probed ? "Mrays/s of each form on the probe's rays (the fastest of its runs):\n\n"
                 : "Mrays/s of each form on the whole set (median):\n\n")
      << goal_forms_table(result, false).markdown() << '\n';
  if (goal_config(result)["embree_robust"].get<bool>()) {
    out << "Robust (RTC_SCENE_FLAG_ROBUST):\n\n" << goal_forms_table(result, true).markdown() << '\n';
  }
  out << "### Builds\n\n" << goal_builds_table(result).markdown() << '\n';
  return out.str();
}

}  // namespace rtaccel::bench
