#include "bench/goal_cell.hpp"

#include <string>

#include "bench/interleaved_timing.hpp"
#include "bench/statistics.hpp"

namespace rtaccel::bench {
namespace {

// One timed tracer's figures, as trace_set writes a kind's.
Json measurement_json(const TimedRuns& runs, std::size_t rays, const SampleAnswers* reference) {
  Json json;
  json["runs"] = runs.times_ms.size();
  json["times_ms"] = runs.times_ms;
  json["median_ms"] = median(runs.times_ms);
  json["mrays_per_s"] = median_mrays_per_s(runs, rays);
  json["hits"] = runs.hits;
  compare_with_reference(json, runs.answers, reference);
  return json;
}

}  // namespace

Json measure_goal_cell(const RaySet& set, const std::vector<std::size_t>& sample_index,
                       const SampleAnswers* reference, const GoalTracers& tracers, const FormChoice& choice,
                       const BenchConfig& config, const Progress& progress) {
  const bool closest = is_closest_hit(set.kind);
  const char* kind = gen::to_string(set.kind);
  const std::size_t rays = set.rays.size();

  // The structure twice, then each variant's chosen candidates.
  std::vector<const Accelerator*> timed_tracers = {tracers.batch, tracers.single};
  std::vector<std::size_t> position[2];  // of choice.measured[v][m] in timed_tracers
  for (int v = 0; v < 2; ++v) {
    for (std::size_t c : choice.measured[v]) {
      position[v].push_back(timed_tracers.size());
      timed_tracers.push_back(tracers.embree->variant[v][c].tracer.get());
    }
  }
  progress.say(config.goal.accel + " vs embree, " + std::to_string(tracers.threads) + " threads",
               std::string("trace ") + kind);
  const std::vector<TimedRuns> timed = time_interleaved(timed_tracers, set.rays, closest, config.goal.repeat,
                                                        config.max_seconds_per_kind * 1e3, sample_index);

  Json cell;
  cell["kind"] = kind;
  cell["query"] = closest ? "closest" : "any";
  cell["threads"] = tracers.threads;
  cell["rays"] = rays;
  cell["accel"]["batch"] = measurement_json(timed[0], rays, reference);
  cell["accel"]["single"] = measurement_json(timed[1], rays, reference);
  const double batch_rate = median_mrays_per_s(timed[0], rays);
  const double single_rate = median_mrays_per_s(timed[1], rays);

  for (int v = 0; v < 2; ++v) {
    const char* name = v == 0 ? "embree" : "embree_robust";
    const std::string prefix = v == 0 ? "" : "robust_";
    cell[name] = nullptr;
    cell[prefix + "batch_ratio"] = nullptr;
    cell[prefix + "single_ratio"] = nullptr;
    if (choice.measured[v].empty()) continue;
    const std::vector<EmbreeCandidate>& candidates = tracers.embree->variant[v];
    const auto rate = [&](std::size_t m) { return median_mrays_per_s(timed[position[v][m]], rays); };
    const auto entry = [&](std::size_t m) {
      const EmbreeCandidate& candidate = candidates[choice.measured[v][m]];
      Json json = measurement_json(timed[position[v][m]], rays, reference);
      json["device_config"] = candidate.device_config;
      json["query"] = to_string(candidate.query);
      return json;
    };
    std::size_t best = 0;
    std::size_t single = choice.measured[v].size();  // none yet
    for (std::size_t m = 0; m < choice.measured[v].size(); ++m) {
      if (rate(m) > rate(best)) best = m;
      const bool is_single = candidates[choice.measured[v][m]].query == EmbreeQuery::single;
      if (is_single && (single == choice.measured[v].size() || rate(m) > rate(single))) single = m;
    }
    Json variant;
    variant["best"] = entry(best);
    variant["single"] = single == choice.measured[v].size() ? Json(nullptr) : entry(single);
    variant["measured"] = Json::array();
    for (std::size_t m = 0; m < choice.measured[v].size(); ++m) variant["measured"].push_back(entry(m));
    variant["forms"] = choice.probed[v].empty() ? variant["measured"] : choice.probed[v];
    cell[name] = variant;
    cell[prefix + "batch_ratio"] = rate(best) > 0 ? Json(batch_rate / rate(best)) : Json(nullptr);
    if (variant["single"].is_object() && rate(single) > 0) cell[prefix + "single_ratio"] = single_rate / rate(single);
  }
  return cell;
}

}  // namespace rtaccel::bench
