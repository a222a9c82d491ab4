#include "bench/threshold_choice.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "bench/motion_run.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::bench {
namespace {

struct TrackCost {
  std::size_t rebuilds = 0;
  double update_ms = 0;
  double trace_ms = 0;  // for the budget
};

TrackCost track_cost(const Json& per_frame, const std::string& track, double ray_budget) {
  TrackCost cost;
  for (const Json& record : per_frame) {
    const Json& figures = record[track];
    cost.update_ms += figures["update_ms"].get<double>();
    const double mrays = figures["mrays_per_s"].get<double>();
    cost.trace_ms += mrays > 0 ? ray_budget / (mrays * 1e3) : std::numeric_limits<double>::infinity();
    cost.rebuilds += figures["rebuilt"].get<bool>() ? 1 : 0;
  }
  return cost;
}

Json row(const TrackCost& cost, const std::string& track) {
  Json json;
  json["track"] = track;
  json["rebuilds"] = cost.rebuilds;
  json["update_ms"] = cost.update_ms;
  json["trace_ms"] = cost.trace_ms;
  json["total_ms"] = cost.update_ms + cost.trace_ms;
  return json;
}

// The threshold of least total time at `ray_budget`; NaN when none ran.
double best_threshold(const Json& per_frame, const std::vector<double>& thresholds, double ray_budget,
                      double& best_total) {
  double best = std::numeric_limits<double>::quiet_NaN();
  best_total = std::numeric_limits<double>::infinity();
  for (const double threshold : thresholds) {
    const TrackCost cost = track_cost(per_frame, threshold_track(threshold), ray_budget);
    if (cost.update_ms + cost.trace_ms < best_total) {
      best_total = cost.update_ms + cost.trace_ms;
      best = threshold;
    }
  }
  return best;
}

}  // namespace

Json threshold_table(const Json& motion, const std::vector<double>& thresholds, double ray_budget) {
  const Json& per_frame = motion["per_frame"];
  Json table;
  table["ray_budget"] = ray_budget;
  table["default_max_sah_growth"] = RebuildPolicy{}.max_sah_growth;
  Json rows = Json::array();
  for (const double threshold : thresholds) {
    const std::string track = threshold_track(threshold);
    Json json = row(track_cost(per_frame, track, ray_budget), track);
    json["max_sah_growth"] = threshold;
    rows.push_back(std::move(json));
  }
  for (const char* track : {kRefitTrack, kRebuildTrack}) rows.push_back(row(track_cost(per_frame, track, ray_budget), track));
  table["rows"] = std::move(rows);
  double total = 0;
  const double best = best_threshold(per_frame, thresholds, ray_budget, total);
  table["best_max_sah_growth"] = !std::isnan(best) ? Json(best) : Json();
  table["best_total_ms"] = !std::isnan(best) ? Json(total) : Json();
  Json by_budget = Json::array();
  for (const double factor : {1.0 / 16, 0.25, 1.0, 4.0}) {
    Json json;
    json["ray_budget"] = ray_budget * factor;
    const double at = best_threshold(per_frame, thresholds, ray_budget * factor, total);
    json["best_max_sah_growth"] = !std::isnan(at) ? Json(at) : Json();
    json["best_total_ms"] = !std::isnan(at) ? Json(total) : Json();
    by_budget.push_back(std::move(json));
  }
  table["best_by_budget"] = std::move(by_budget);
  return table;
}

}  // namespace rtaccel::bench
