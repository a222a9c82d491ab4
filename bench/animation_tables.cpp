#include "bench/animation_tables.hpp"

#include <cmath>
#include <cstdint>
#include <sstream>

#include "bench/number_format.hpp"

namespace rtaccel::bench {
namespace {

std::string track_label(const Json& mode) {
  const std::string track = mode["track"].get<std::string>();
  if (mode["implementation"] == "embree") return track == "embree_refit" ? "embree refit" : "embree rebuild";
  const std::string policy = mode["policy"].get<std::string>();
  if (policy == "always_refit") return "refit only";
  if (policy == "always_rebuild") return "rebuild every frame";
  std::ostringstream label;
  label << "policy " << mode["max_sah_growth"].get<double>();
  if (track == "policy") label << " (default)";
  return label.str();
}

// "0 / 768": mismatches with naive over every checked frame's sample.
std::string agreement_cell(const Json& motion, const std::string& track) {
  std::uint64_t mismatches = 0, rays = 0;
  for (const Json& check : motion["agreement"]) {
    if (!check.contains(track)) continue;
    mismatches += check[track]["sample_hit_mismatches"].get<std::uint64_t>() +
                  check[track]["sample_prim_mismatches"].get<std::uint64_t>();
    rays += check["sample_rays"].get<std::uint64_t>();
  }
  return rays == 0 ? "-" : with_commas(mismatches) + " / " + with_commas(rays);
}

// 1048576 -> "1M", 262144 -> "256k" (binary prefixes: budgets are powers of two).
std::string budget_text(double rays) {
  auto number = [](double value) {
    return value == std::floor(value) ? with_commas(std::uint64_t(value)) : significant(value);
  };
  if (rays >= 1 << 20) return number(rays / double(1 << 20)) + "M";
  if (rays >= 1 << 10) return number(rays / double(1 << 10)) + "k";
  return number(rays);
}

std::string threshold_text(const Json& value) {
  if (!value.is_number()) return "-";
  std::ostringstream out;
  out << value.get<double>();
  return out.str();
}

std::string megabytes(const Json& bytes) { return significant(number_or_zero(bytes) / 1e6); }

}  // namespace

Table motion_table(const Json& motion) {
  Table table{{"mode", "update ms", "Mrays/s", "early", "late", "rebuilds", "max SAH growth", "vs naive"},
              {false, true, true, true, true, true, true, true},
              {}};
  for (const Json& mode : motion["modes"]) {
    const std::string track = mode["track"].get<std::string>();
    table.rows.push_back({track_label(mode), significant(number_or_zero(mode["mean_update_ms"])),
                          significant(number_or_zero(mode["mean_mrays_per_s"])),
                          significant(number_or_zero(mode["early_mrays_per_s"])),
                          significant(number_or_zero(mode["late_mrays_per_s"])),
                          with_commas(mode["rebuilds"].get<std::uint64_t>()),
                          mode.contains("max_sah_growth_seen")
                              ? significant(number_or_zero(mode["max_sah_growth_seen"])) + "x"
                              : "-",
                          agreement_cell(motion, track)});
  }
  return table;
}

Table threshold_rows(const Json& motion) {
  const Json& thresholds = motion["thresholds"];
  Table table{{"max_sah_growth", "rebuilds", "update ms", "trace ms (" + budget_text(number_or_zero(thresholds["ray_budget"])) +
                                                            " rays/frame)",
               "total ms"},
              {false, true, true, true, true},
              {}};
  const Json& best = thresholds["best_max_sah_growth"];
  for (const Json& row : thresholds["rows"]) {
    std::string name;
    if (row.contains("max_sah_growth")) {
      std::ostringstream label;
      label << row["max_sah_growth"].get<double>();
      if (row["track"] == "policy") label << " (default)";
      if (best.is_number() && best.get<double>() == row["max_sah_growth"].get<double>()) label << " best";
      name = label.str();
    } else {
      name = row["track"] == "refit" ? "refit only" : "rebuild every frame";
    }
    table.rows.push_back({name, with_commas(row["rebuilds"].get<std::uint64_t>()),
                          significant(number_or_zero(row["update_ms"])), significant(number_or_zero(row["trace_ms"])),
                          significant(number_or_zero(row["total_ms"]))});
  }
  return table;
}

std::string threshold_verdict(const Json& motion) {
  const Json& thresholds = motion["thresholds"];
  std::ostringstream out;
  out << "Best max_sah_growth for " << motion["motion"].get<std::string>() << ": ";
  if (!thresholds["best_max_sah_growth"].is_number()) return out.str() + "-";
  out << thresholds["best_max_sah_growth"].get<double>() << " at "
      << budget_text(number_or_zero(thresholds["ray_budget"])) << " rays per frame (";
  bool first = true;
  for (const Json& at : thresholds["best_by_budget"]) {
    out << (first ? "" : ", ") << budget_text(number_or_zero(at["ray_budget"])) << ": "
        << threshold_text(at["best_max_sah_growth"]);
    first = false;
  }
  out << "; the default is " << thresholds["default_max_sah_growth"].get<double>() << ")";
  return out.str();
}

Table forest_table(const Json& forest) {
  Table table{{"implementation", "build ms", "update ms", "top level ms", "primary", "diffuse", "shadow", "MB"},
              {false, true, true, true, true, true, true, true},
              {}};
  auto add = [&](const std::string& name, const Json& side, const std::string& bytes) {
    const Json& rates = side["mean_mrays_per_s"];
    table.rows.push_back({name, significant(number_or_zero(side["build_ms"])),
                          significant(number_or_zero(side["mean_update_ms"])),
                          side.contains("mean_top_level_ms") ? significant(number_or_zero(side["mean_top_level_ms"])) : "-",
                          significant(number_or_zero(rates["primary"])), significant(number_or_zero(rates["diffuse"])),
                          significant(number_or_zero(rates["shadow"])), bytes});
  };
  add("rtaccel (" + forest["rtaccel"]["accel"].get<std::string>() + ")", forest["rtaccel"],
      megabytes(forest["rtaccel"]["bytes"]));
  if (forest.contains("embree")) {
    add("embree (" + forest["embree"]["build_quality"].get<std::string>() + ")", forest["embree"],
        megabytes(forest["embree"]["device_bytes"]));
  }
  return table;
}

std::vector<std::string> forest_notes(const Json& forest) {
  std::vector<std::string> notes;
  std::ostringstream what;
  what << with_commas(forest["instances"].get<std::uint64_t>()) << " instances of " << forest["meshes"].size()
       << " meshes (";
  bool first = true;
  for (const Json& mesh : forest["meshes"]) {
    what << (first ? "" : ", ") << mesh["name"].get<std::string>();
    first = false;
  }
  what << "; " << with_commas(forest["mesh_triangles"].get<std::uint64_t>()) << " triangles in memory, "
       << with_commas(forest["instanced_triangles"].get<std::uint64_t>()) << " seen through the instances) on a "
       << significant(number_or_zero(forest["ground_side"])) << "-unit square; every instance moves every frame, "
       << forest["frames"].get<unsigned>() << " frames, " << with_commas(forest["rays_per_kind"].get<std::uint64_t>())
       << " rays per kind. Update: set_transform on every instance and commit (Embree: rtcSetGeometryTransform, "
          "rtcCommitGeometry on each, rtcCommitScene). MB: rtaccel's SceneStats::bytes of the forest ("
       << megabytes(forest["rtaccel"]["forest_bytes"]) << ") plus each mesh's scene ("
       << megabytes(forest["rtaccel"]["mesh_bytes"]) << "); Embree: what its device holds (memory monitor), its "
          "vertex and index buffers included.";
  notes.push_back(what.str());
  if (forest.contains("embree")) {
    std::uint64_t rays = 0, hit = 0, surface = 0, shadow = 0;
    for (const Json& record : forest["per_frame"]) {
      const Json& agreement = record["agreement_with_embree"];
      for (const char* kind : {"primary", "diffuse"}) {
        rays += agreement[kind]["rays"].get<std::uint64_t>();
        hit += agreement[kind]["hit_mismatches"].get<std::uint64_t>();
        surface += agreement[kind]["surface_mismatches"].get<std::uint64_t>();
      }
      shadow += agreement["shadow_mismatches"].get<std::uint64_t>();
    }
    notes.push_back("Agreement with Embree over all frames: " + with_commas(hit) + " hit/miss and " +
                    with_commas(surface) + " different-surface answers in " + with_commas(rays) +
                    " primary and diffuse rays, " + with_commas(shadow) + " different shadow answers.");
  }
  return notes;
}

std::string animation_text(const Json& animation) {
  std::ostringstream out;
  for (const Json& motion : animation["motions"]) {
    out << "\nanimation: " << motion["motion"].get<std::string>() << " of " << motion["mesh"].get<std::string>()
        << ", " << with_commas(motion["triangles"].get<std::uint64_t>()) << " triangles, "
        << motion["frames"].get<unsigned>() << " frames, "
        << with_commas(motion["rays_per_frame"].get<std::uint64_t>()) << " diffuse rays per frame\n";
    out << motion_table(motion).text() << '\n' << threshold_rows(motion).text();
    out << "  " << threshold_verdict(motion) << '\n';
  }
  if (animation.contains("forest")) {
    out << "\nforest:\n" << forest_table(animation["forest"]).text();
    for (const std::string& note : forest_notes(animation["forest"])) out << "  " << note << '\n';
  }
  return out.str();
}

std::string animation_markdown(const Json& animation) {
  std::ostringstream out;
  out << "## Animation\n\n";
  out << "Each motion deforms one mesh over its frames; every mode keeps its own Scene of that one mesh up to date "
         "(update_vertices + commit; Embree: rtcUpdateGeometryBuffer + rtcCommitScene) and traces the same diffuse "
         "rays, generated per frame from the rebuilt structure. update ms: the whole update, refit and any rebuild; "
         "Mrays/s: the fastest of the frame's runs, averaged over the frames; early, late: averaged over the first and "
         "the last tenth of the frames; "
         "max SAH growth: the largest SAH cost over the cost right after the last build; vs naive: answers that "
         "differ from naive's on the checked frames' sample rays.\n\n";
  for (const Json& motion : animation["motions"]) {
    out << "### " << motion["motion"].get<std::string>() << " of " << motion["mesh"].get<std::string>() << "\n\n";
    out << with_commas(motion["triangles"].get<std::uint64_t>()) << " triangles, "
        << motion["frames"].get<unsigned>() << " frames, "
        << with_commas(motion["rays_per_frame"].get<std::uint64_t>()) << " diffuse rays per frame, structure "
        << motion["accel"].get<std::string>() << ".\n\n";
    out << motion_table(motion).markdown() << '\n';
    if (motion.contains("chart_image")) {
      out << "![" << motion["motion"].get<std::string>() << ": Mrays/s per frame](" << motion["chart_image"].get<std::string>()
          << ")\n\n";
    }
    out << "Threshold of refit_or_rebuild (each ran as its own mode over the same frames; total: update time plus "
           "the time its structures would take for the ray budget at the speed they reached each frame):\n\n";
    out << threshold_rows(motion).markdown() << '\n' << markdown_escape(threshold_verdict(motion)) << ".\n\n";
  }
  if (animation.contains("forest")) {
    out << "### Forest\n\n" << forest_table(animation["forest"]).markdown() << '\n';
    for (const std::string& note : forest_notes(animation["forest"])) out << markdown_escape(note) << "\n\n";
  }
  return out.str();
}

}  // namespace rtaccel::bench
