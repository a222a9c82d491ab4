#include "bench/builder_run.hpp"

#include <algorithm>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench/clock.hpp"
#include "bench/embree_tracer.hpp"
#include "bench/line_chart.hpp"
#include "bench/svg_chart.hpp"
#include "bench/number_format.hpp"
#include "bench/text_table.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/render/image.hpp"

namespace rtaccel::bench {

namespace {

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

// One way to build a structure over the scene: rtaccel's wide BVH with one
// of its builders, or Embree at one build quality. build(threads) makes a
// structure; prepare_trace(threads) makes the one the trace uses (rtaccel's
// structures trace on the thread count they were built with; Embree's take
// it per call); release() frees it.
struct Contender {
  std::string name;
  std::function<void(unsigned threads)> build;
  std::function<void(unsigned threads)> prepare_trace;
  std::function<void(std::span<const Ray>, std::span<Hit>, std::span<std::uint8_t>, bool occluded)> trace;
  std::function<double()> bytes;
  std::function<void()> release;
};

// compact: bvh8-compact over the bench's own mesh, shared (not copied), so
// that its bytes are the structure's beyond the mesh.
Contender wide_contender(const TriangleMesh& mesh, const BenchConfig& config, const std::string& builder,
                         bool compact = false) {
  auto accel = std::make_shared<std::unique_ptr<Accelerator>>();
  Contender contender;
  contender.name = (compact ? "bvh8-compact " : "bvh8 ") + builder;
  contender.build = [&mesh, &config, builder, compact, accel](unsigned threads) {
    BuildOptions options = config.build;
    options.accel = "bvh8";
    options.wide_builder = builder;
    options.threads = threads;
    // The mesh outlives every contender: a shared pointer that owns nothing.
    *accel = compact ? make_compact_accelerator(std::shared_ptr<const TriangleMesh>(std::shared_ptr<void>(), &mesh),
                                                options)
                     : make_accelerator(mesh, options);
  };
  contender.prepare_trace = contender.build;
  contender.trace = [accel](std::span<const Ray> rays, std::span<Hit> hits, std::span<std::uint8_t> occluded,
                            bool any) {
    if (any) {
      (*accel)->occluded(rays, occluded);
    } else {
      (*accel)->intersect(rays, hits);
    }
  };
  contender.bytes = [accel] { return double((*accel)->stats().total_bytes()); };
  contender.release = [accel] { accel->reset(); };
  return contender;
}

Contender embree_contender(const TriangleMesh& mesh, const std::string& quality) {
  auto scene = std::make_shared<std::shared_ptr<const EmbreeScene>>();
  auto trace_threads = std::make_shared<unsigned>(0);
  Contender contender;
  contender.name = "embree " + quality;
  contender.build = [&mesh, quality, scene](unsigned threads) {
    EmbreeOptions options;
    options.quality = quality;
    options.threads = threads;
    *scene = make_embree_scene(mesh, options);
  };
  contender.prepare_trace = [trace_threads](unsigned threads) { *trace_threads = threads; };
  // Embree's stream API: its own way of tracing a batch.
  contender.trace = [scene, trace_threads](std::span<const Ray> rays, std::span<Hit> hits,
                                           std::span<std::uint8_t> occluded, bool any) {
    const EmbreeQuery query =
        (*scene)->supports(EmbreeQuery::stream_incoherent) ? EmbreeQuery::stream_incoherent : EmbreeQuery::single;
    if (any) {
      (*scene)->occluded(query, *trace_threads, rays, occluded);
    } else {
      (*scene)->intersect(query, *trace_threads, rays, hits);
    }
  };
  contender.bytes = [scene] { return double((*scene)->device_bytes()); };
  contender.release = [scene] { scene->reset(); };
  return contender;
}

}  // namespace

LineChart pareto_chart(const Json& entry) {
  LineChart chart;
  const unsigned threads = entry["trace_threads"].get<unsigned>();
  const unsigned build_threads = entry["chart_build_threads"].get<unsigned>();
  chart.title = entry["scene"].get<std::string>() + ": build time against trace time (lower left is better)";
  chart.x_label = "build ms (" + std::to_string(build_threads) + " threads)";
  chart.y_label = "ns per " + entry["kind"].get<std::string>() + " ray (" + std::to_string(threads) + " threads)";
  // The report's palette: a colour for each of its ten first series, so
  // every builder and Embree quality has its own.
  for (const Json& contender : entry["contenders"]) {
    ChartSeries series;
    series.name = contender["name"].get<std::string>();
    series.colour = series_colour(chart.series.size());
    series.markers = true;
    series.x = {contender["build_ms"][std::to_string(build_threads)].get<double>()};
    series.y = {contender["trace_ns_per_ray"].get<double>()};
    chart.series.push_back(std::move(series));
  }
  // Both axes from 0, so that distances read as ratios.
  chart.x_min = 0;
  double x_max = 0, y_max = 0;
  for (const ChartSeries& series : chart.series) {
    x_max = std::max(x_max, series.x[0]);
    y_max = std::max(y_max, series.y[0]);
  }
  chart.x_max = x_max * 1.1;
  chart.y_min = 0;
  chart.y_max = y_max * 1.15;
  return chart;
}

namespace {


}  // namespace

Json run_builders(const std::string& name, const TriangleMesh& mesh, const BenchConfig& config,
                  unsigned trace_threads, const std::filesystem::path& images_dir) {
  const BuildersConfig& builders = config.builders;
  if (builders.threads.empty() || builders.repeat == 0)
    throw InvalidOptions("builders: at least one thread count and one repeat");
  std::vector<Contender> contenders = {wide_contender(mesh, config, "sah"), wide_contender(mesh, config, "morton"),
                                       wide_contender(mesh, config, "sah", true)};
  if (embree_available())
    for (const char* quality : {"low", "medium", "high"}) contenders.push_back(embree_contender(mesh, quality));

  // The rays: from the default build, the same for every contender.
  BuildOptions generator_options = config.build;
  generator_options.accel = "bvh8";
  generator_options.threads = trace_threads;
  gen::RayOptions ray_options;
  ray_options.width = config.width;
  ray_options.height = config.height;
  ray_options.seed = config.seed;
  const std::vector<Ray> rays =
      gen::generate_rays(builders.kind, mesh, *make_accelerator(mesh, generator_options), ray_options);
  const bool any = builders.kind == gen::RayKind::shadow;
  std::vector<Hit> hits(rays.size());
  std::vector<std::uint8_t> occluded(rays.size());
  std::vector<Hit> first_hits;
  std::vector<std::uint8_t> first_occluded;

  Json entry;
  entry["scene"] = name;
  entry["triangles"] = mesh.triangle_count();
  entry["kind"] = gen::to_string(builders.kind);
  entry["rays"] = rays.size();
  entry["trace_threads"] = trace_threads;
  entry["build_threads"] = builders.threads;
  entry["chart_build_threads"] = builders.threads.back();
  entry["contenders"] = Json::array();
  for (Contender& contender : contenders) {
    Json row;
    row["name"] = contender.name;
    row["build_ms"] = Json::object();
    for (unsigned threads : builders.threads) {
      std::vector<double> times;
      for (unsigned r = 0; r < builders.repeat; ++r) {
        const auto start = Clock::now();
        contender.build(threads);
        times.push_back(ms_since(start));
      }
      row["build_ms"][std::to_string(threads)] = median(times);
    }
    row["bytes_per_triangle"] = mesh.triangle_count() == 0 ? 0.0 : contender.bytes() / double(mesh.triangle_count());
    contender.prepare_trace(trace_threads);
    std::vector<double> trace_ms;
    for (unsigned r = 0; r < builders.repeat; ++r) {
      const auto start = Clock::now();
      contender.trace(rays, hits, occluded, any);
      trace_ms.push_back(ms_since(start));
    }
    row["trace_ns_per_ray"] = rays.empty() ? 0.0 : median(trace_ms) * 1e6 / double(rays.size());
    // The answers against the first contender's (bvh8 sah, exact): another
    // exact tree gives the same; Embree's non-robust test may differ on
    // rays through shared edges.
    if (first_hits.empty()) {
      first_hits = hits;
      first_occluded = occluded;
    }
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < rays.size(); ++i)
      mismatches += any ? occluded[i] != first_occluded[i] : hits[i].prim != first_hits[i].prim;
    row["answers_differing_from_first"] = mismatches;
    contender.release();
    entry["contenders"].push_back(std::move(row));
  }
  // Each build time against Embree medium's at the same thread count.
  const Json* medium = nullptr;
  for (const Json& row : entry["contenders"])
    if (row["name"] == "embree medium") medium = &row;
  for (Json& row : entry["contenders"]) {
    row["build_x_embree_medium"] = Json::object();
    for (unsigned threads : builders.threads) {
      const std::string key = std::to_string(threads);
      row["build_x_embree_medium"][key] =
          medium ? Json(row["build_ms"][key].get<double>() / (*medium)["build_ms"][key].get<double>()) : Json(nullptr);
    }
  }
  if (!images_dir.empty()) {
    const std::filesystem::path file = images_dir / ("builders-" + name + ".png");
    render::write_png(draw_line_chart(pareto_chart(entry)), file);
    entry["chart_image"] = "images/" + file.filename().string();
  }
  return entry;
}

namespace {

Table builders_table(const Json& entry) {
  Table table;
  table.headers = {"builder"};
  for (const Json& threads : entry["build_threads"]) table.headers.push_back("build ms " + std::to_string(threads.get<unsigned>()) + "t");
  for (const Json& threads : entry["build_threads"])
    table.headers.push_back("x embree medium " + std::to_string(threads.get<unsigned>()) + "t");
  table.headers.push_back("B/tri");
  table.headers.push_back(entry["kind"].get<std::string>() + " ns/ray");
  table.right.assign(table.headers.size(), true);
  table.right[0] = false;
  for (const Json& row : entry["contenders"]) {
    std::vector<std::string> cells = {row["name"].get<std::string>()};
    for (const Json& threads : entry["build_threads"])
      cells.push_back(significant(row["build_ms"][std::to_string(threads.get<unsigned>())].get<double>()));
    for (const Json& threads : entry["build_threads"])
      cells.push_back(ratio_text(row["build_x_embree_medium"][std::to_string(threads.get<unsigned>())]));
    cells.push_back(significant(row["bytes_per_triangle"].get<double>()));
    cells.push_back(significant(row["trace_ns_per_ray"].get<double>()));
    table.rows.push_back(std::move(cells));
  }
  return table;
}

std::string heading(const Json& entry) {
  return entry["scene"].get<std::string>() + " (" + with_commas(entry["triangles"].get<std::uint64_t>()) +
         " triangles): builders, trace on " + std::to_string(entry["trace_threads"].get<unsigned>()) + " threads";
}

const char* kNote =
    "Build ms: median of the builds on each thread count (rtaccel: make_accelerator, statistics included; Embree: "
    "device, buffers and rtcCommitScene). Trace: the last build, the median of the traces, Embree through its "
    "incoherent stream API. Embree's bytes are its device's by the memory monitor, its copy of the vertex and index "
    "buffers included; rtaccel's are the structure's.";

}  // namespace

std::string builders_text(const Json& builders) {
  std::ostringstream out;
  for (const Json& entry : builders) out << '\n' << heading(entry) << ":\n" << builders_table(entry).text();
  if (!builders.empty()) out << "  " << kNote << '\n';
  return out.str();
}

std::string builders_markdown(const Json& builders) {
  std::ostringstream out;
  if (builders.empty()) return "";
  out << "## Builders\n\n" << kNote << "\n";
  for (const Json& entry : builders) {
    out << "\n### " << heading(entry) << "\n\n" << builders_table(entry).markdown() << '\n';
    if (entry.contains("chart_image"))
      out << "![" << entry["scene"].get<std::string>() << ": build time against trace time]("
          << entry["chart_image"].get<std::string>() << ")\n";
  }
  return out.str();
}

}  // namespace rtaccel::bench
