#include "bench/animation.hpp"

#include <algorithm>
#include <system_error>
#include <vector>

#include "bench/clock.hpp"
#include "bench/forest_run.hpp"
#include "bench/line_chart.hpp"
#include "bench/motion_run.hpp"
#include "bench/motions.hpp"
#include "bench/number_format.hpp"
#include "bench/threshold_choice.hpp"
#include "rtaccel/render/image.hpp"

namespace rtaccel::bench {
namespace {

// The meshes the motions prefer, in order: armadillo is the smaller of the
// two (52,000 triangles), so 100 frames of rebuilds stay affordable.
const std::vector<std::string> kMotionMeshes = {"armadillo.off", "bunny00.off"};
constexpr const char* kProceduralMotionMesh = "sphere:50";

struct ChartLine {
  const char* track;
  const char* label;
  render::Rgb8 colour;
  bool dashed;
};

constexpr ChartLine kChartLines[] = {
    {kRefitTrack, "refit only", {214, 39, 40}, false},
    {kRebuildTrack, "rebuild every frame", {31, 119, 180}, false},
    {kPolicyTrack, "policy (default)", {44, 160, 44}, false},
    {kEmbreeRefitTrack, "embree refit", {255, 127, 14}, true},
    {kEmbreeRebuildTrack, "embree rebuild", {148, 103, 189}, true},
};

// A centred running mean over `window` values (fewer at the ends).
std::vector<double> running_mean(const std::vector<double>& values, std::size_t window) {
  const std::size_t half = window / 2;
  std::vector<double> smooth(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::size_t first = i >= half ? i - half : 0, last = std::min(values.size() - 1, i + half);
    double sum = 0;
    for (std::size_t j = first; j <= last; ++j) sum += values[j];
    smooth[i] = sum / double(last - first + 1);
  }
  return smooth;
}

// Trace speed against frame, one line per track that ran. The lines are
// running means over about a tenth of the frames: one frame's few
// milliseconds of tracing on a shared machine swing by half, while the
// trend across frames is what the chart is for (bench.json has every frame).
}  // namespace

LineChart motion_chart(const Json& motion) {
  LineChart chart;
  chart.title = motion["motion"].get<std::string>() + " of " + scene_file_name(motion["mesh"].get<std::string>()) +
                " (" + with_commas(motion["triangles"].get<std::uint64_t>()) + " triangles): " +
                with_commas(motion["rays_per_frame"].get<std::uint64_t>()) + " diffuse rays per frame";
  chart.x_label = "frame";
  const Json& frames = motion["per_frame"];
  const std::size_t window = std::max<std::size_t>(1, frames.size() / 11) | 1;
  chart.y_label = window > 1 ? "Mrays/s (running mean of " + std::to_string(window) + " frames)" : "Mrays/s";
  for (const ChartLine& line : kChartLines) {
    if (frames.empty() || !frames[0].contains(line.track)) continue;
    ChartSeries series{line.label, line.colour, line.dashed, {}, {}};
    for (const Json& record : frames) {
      series.x.push_back(record["frame"].get<double>());
      series.y.push_back(record[line.track]["mrays_per_s"].get<double>());
    }
    series.y = running_mean(series.y, window);
    chart.series.push_back(std::move(series));
  }
  return chart;
}

namespace {


Json config_json(const AnimationConfig& animation, const std::string& mesh, const std::vector<std::string>& forest) {
  Json json;
  json["motions"] = animation.motions;
  json["mesh"] = mesh;
  json["frames"] = animation.frames;
  json["width"] = animation.width;
  json["height"] = animation.height;
  json["repeat"] = animation.repeat;
  json["thresholds"] = animation.thresholds;
  json["ray_budget"] = animation.ray_budget;
  json["checked_frames"] = animation.checked_frames;
  json["forest_instances"] = animation.forest_instances;
  json["forest_frames"] = animation.forest_frames;
  json["forest_width"] = animation.forest_width;
  json["forest_height"] = animation.forest_height;
  json["forest_meshes"] = forest;
  return json;
}

}  // namespace

void check_animation_config(const AnimationConfig& animation) {
  if (animation.frames == 0 || animation.width == 0 || animation.height == 0 || animation.forest_width == 0 ||
      animation.forest_height == 0) {
    throw InvalidOptions("animation: frames and rays per frame must be at least 1");
  }
  for (const double threshold : animation.thresholds) {
    if (!(threshold >= 1.0)) throw InvalidOptions("animation: every max_sah_growth threshold must be at least 1");
  }
  for (const std::string& name : animation.motions) {
    if (name != "twist" && name != "explode")
      throw InvalidOptions("animation: unknown motion \"" + name + "\" (expected twist or explode)");
  }
}

bool animation_wanted(const BenchConfig& config) {
  if (config.animation.enabled) return *config.animation.enabled;
  return config.scenes.empty() && config.accels.empty();
}

std::string animation_mesh(const AnimationConfig& animation, const std::filesystem::path& mesh_dir) {
  if (!animation.mesh.empty()) return animation.mesh;
  for (const std::string& name : kMotionMeshes) {
    std::error_code error;
    const std::filesystem::path file = mesh_dir / name;
    if (std::filesystem::is_regular_file(file, error) && std::filesystem::file_size(file, error) > 0 && !error)
      return file.string();
  }
  return kProceduralMotionMesh;
}

Json run_animation(const BenchConfig& config, bool embree, const std::filesystem::path& mesh_dir,
                   const std::filesystem::path& images_dir, Progress& progress) {
  const AnimationConfig& animation = config.animation;
  check_animation_config(animation);
  const auto start = Clock::now();
  const std::string mesh_spec = animation_mesh(animation, mesh_dir);
  const std::vector<std::string> forest_specs = forest_mesh_specs(animation, mesh_dir);
  Json json;
  json["config"] = config_json(animation, mesh_spec, forest_specs);
  const bool forest = animation.forest_instances > 0 && animation.forest_frames > 0;
  const std::size_t steps = animation.motions.size() + (forest ? 1 : 0);
  std::size_t step = 0;
  progress.scene(step, steps, "animation: load " + mesh_spec);
  const TriangleMesh mesh = load_scene(mesh_spec);
  json["motions"] = Json::array();
  for (const std::string& name : animation.motions) {
    progress.scene(step++, steps, "animation: " + name);
    const Motion motion = make_motion(name, mesh, config.seed);
    Json entry = run_motion(motion, mesh_spec, config, embree, progress);
    entry["thresholds"] = threshold_table(entry, animation.thresholds, animation.ray_budget);
    if (!images_dir.empty()) {
      const std::filesystem::path file = images_dir / ("animation-" + name + ".png");
      render::write_png(draw_line_chart(motion_chart(entry)), file);
      entry["chart_image"] = "images/" + file.filename().string();
    }
    json["motions"].push_back(std::move(entry));
  }
  if (forest) {
    progress.scene(step++, steps, "animation: forest of " + with_commas(animation.forest_instances));
    json["forest"] = run_forest(forest_specs, config, embree, progress);
  }
  json["wall_s"] = ms_since(start) / 1e3;
  return json;
}

AnimationConfig quick_animation_config() {
  AnimationConfig quick;
  quick.motions = {"twist"};
  quick.mesh = "sphere:20";  // 8,000 triangles
  quick.frames = 8;
  quick.width = 32;
  quick.height = 32;
  quick.repeat = 1;
  quick.checked_frames = 2;
  quick.forest_instances = 400;
  quick.forest_frames = 2;
  quick.forest_width = 32;
  quick.forest_height = 32;
  quick.forest_meshes = {"sphere:6", "sphere:8", "sphere:10"};
  return quick;
}

}  // namespace rtaccel::bench
