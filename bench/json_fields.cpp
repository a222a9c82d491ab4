#include "bench/json_fields.hpp"

#include <algorithm>
#include <cstddef>

#include "rtaccel/render/render.hpp"

namespace rtaccel::bench {

Json stats_json(const AccelStats& stats) {
  Json json;
  json["accel"] = stats.accel;
  json["triangles"] = stats.triangles;
  json["valid_triangles"] = stats.valid_triangles;
  json["nodes"] = stats.nodes;
  json["leaves"] = stats.leaves;
  json["max_depth"] = stats.max_depth;
  json["mean_leaf_triangles"] = stats.mean_leaf_triangles;
  json["max_leaf_triangles"] = stats.max_leaf_triangles;
  json["bytes_per_node"] = stats.bytes_per_node;
  json["node_bytes"] = stats.node_bytes;
  json["index_bytes"] = stats.index_bytes;
  json["triangle_bytes"] = stats.triangle_bytes;
  json["mesh_copy_bytes"] = stats.mesh_copy_bytes;
  json["total_bytes"] = stats.total_bytes();
  json["bytes_per_triangle"] = stats.bytes_per_triangle();
  json["sah_cost"] = stats.sah_cost;
  json["sah_traversal_cost"] = stats.sah_traversal_cost;
  json["sah_triangle_cost"] = stats.sah_triangle_cost;
  json["build_ms"] = stats.build_ms;
  json["triangle_test"] = stats.triangle_test;
  if (!stats.simd.empty()) json["simd"] = stats.simd;
  if (stats.cells_per_axis[0] > 0) {
    json["cells_per_axis"] = stats.cells_per_axis;
    json["empty_cell_fraction"] = stats.empty_cell_fraction;
  }
  if (stats.references_per_triangle > 0) json["references_per_triangle"] = stats.references_per_triangle;
  return json;
}

Json cost_json(const std::vector<RayCost>& costs) {
  Json json;
  double nodes = 0, triangles = 0, largest = 0;
  for (const RayCost& cost : costs) {
    nodes += cost.nodes_visited;
    triangles += cost.triangles_tested;
    largest = std::max(largest, render::ray_cost(cost));
  }
  const double n = costs.empty() ? 1.0 : double(costs.size());
  json["rays"] = costs.size();
  json["mean_nodes_visited"] = nodes / n;
  json["mean_triangles_tested"] = triangles / n;
  json["mean_cost"] = (nodes + triangles) / n;
  json["p99_cost"] = render::cost_percentile(costs, 0.99);
  json["max_cost"] = largest;
  return json;
}

Json build_options_json(const BuildOptions& build) {
  Json json;
  json["max_leaf_size"] = build.max_leaf_size;
  json["sah_max_leaf_size"] = build.sah_max_leaf_size;
  json["max_depth"] = build.max_depth;
  json["sah_bins"] = build.sah_bins;
  json["sah_traversal_cost"] = build.sah_traversal_cost;
  json["sah_triangle_cost"] = build.sah_triangle_cost;
  json["grid_lambda"] = build.grid_lambda;
  json["grid_max_cells"] = build.grid_max_cells;
  return json;
}

Json goal_config_json(const GoalConfig& goal) {
  Json json;
  json["accel"] = goal.accel;
  json["threads"] = goal.threads;
  json["embree_forms"] = goal.forms == GoalConfig::Forms::all ? "all" : "probe";
  if (goal.forms == GoalConfig::Forms::probe) {
    json["probe_rays"] = goal.probe_rays;
    json["probe_runs"] = goal.probe_runs;
    json["probe_threads"] = 1;
    json["probe_keep"] = goal.probe_keep;
  }
  json["embree_build_quality"] = goal.embree_quality;
  json["embree_robust"] = goal.robust;
  json["repeat"] = goal.repeat;
  json["statistic"] = "median";
  json["batch_target"] = goal.batch_target;
  json["single_target"] = goal.single_target;
  return json;
}

Json config_json(const BenchConfig& effective, const std::vector<std::string>& accels, bool embree,
                 const std::filesystem::path& mesh_dir, unsigned threads) {
  Json cfg;
  cfg["scenes"] = effective.scenes;
  cfg["accels"] = accels;
  if (embree) cfg["accels"].push_back("embree");
  cfg["ray_kinds"] = Json::array();
  for (gen::RayKind kind : effective.ray_kinds) cfg["ray_kinds"].push_back(gen::to_string(kind));
  cfg["width"] = effective.width;
  cfg["height"] = effective.height;
  cfg["rays_per_kind"] = std::size_t(effective.width) * effective.height;
  cfg["threads_requested"] = effective.threads;
  cfg["threads"] = threads;
  cfg["repeat"] = effective.repeat;
  cfg["max_seconds_per_kind"] = effective.max_seconds_per_kind;
  cfg["naive_sample"] = effective.naive_sample;
  cfg["naive_max_tests"] = effective.naive_max_tests;
  cfg["seed"] = effective.seed;
  cfg["quick"] = effective.quick;
  cfg["mesh_dir"] = mesh_dir.string();
  cfg["embree_build_quality"] = effective.embree_quality;
  cfg["embree_device_configs"] = effective.embree_both_isas ? Json({"default", "isa=avx2"}) : Json({"default"});
  cfg["build_options"] = build_options_json(effective.build);
  cfg["goal"] = effective.goal.enabled.value_or(false) ? goal_config_json(effective.goal) : Json(nullptr);
  return cfg;
}

}  // namespace rtaccel::bench
