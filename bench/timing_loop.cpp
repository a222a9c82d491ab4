#include "bench/timing_loop.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>

#include "bench/clock.hpp"
#include "bench/statistics.hpp"

namespace rtaccel::bench {

Json trace_set(const Accelerator& accel, const RaySet& set, bool sampled, const BenchConfig& config,
               const std::vector<std::size_t>& sample_index, SampleAnswers& answers) {
  const std::vector<Ray>& rays = sampled ? set.sample : set.rays;
  const bool closest = is_closest_hit(set.kind);
  std::vector<Hit> hits(closest ? rays.size() : 0);
  std::vector<std::uint8_t> occluded(closest ? 0 : rays.size());
  std::vector<double> times;
  double total_ms = 0;
  const double budget_ms = config.max_seconds_per_kind * 1e3;
  for (unsigned run = 0; run < std::max(1u, config.repeat); ++run) {
    const auto start = Clock::now();
    if (closest) {
      accel.intersect(rays, hits);
    } else {
      accel.occluded(rays, occluded);
    }
    const double ms = ms_since(start);
    times.push_back(ms);
    total_ms += ms;
    if (total_ms + ms > budget_ms) break;
  }

  std::size_t hit_count = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) hit_count += closest ? hits[i].is_hit() : occluded[i] != 0;

  // naive traced the sample itself: its answer j is its ray j.
  std::vector<std::size_t> identity;
  if (sampled) {
    identity.resize(sample_index.size());
    std::iota(identity.begin(), identity.end(), std::size_t{0});
  }
  const std::span<const std::size_t> answer_index = sampled ? std::span<const std::size_t>(identity) : sample_index;
  answers = closest ? closest_hit_answers(hits, answer_index) : any_hit_answers(occluded, answer_index);
  const std::size_t samples = sample_index.size();
  std::size_t sample_hits = 0;
  for (std::uint8_t h : answers.hit) sample_hits += h;

  const double median_ms = median(times);
  Json json;
  json["query"] = closest ? "closest" : "any";
  json["rays"] = rays.size();
  json["runs"] = times.size();
  json["times_ms"] = times;
  json["median_ms"] = median_ms;
  json["mrays_per_s"] = median_ms > 0 ? double(rays.size()) / (median_ms * 1e3) : 0.0;
  json["hits"] = hit_count;
  json["hit_fraction"] = rays.empty() ? 0.0 : double(hit_count) / double(rays.size());
  json["sample_rays"] = samples;
  json["sample_hits"] = sample_hits;
  if (sampled) {
    json["full_set_rays"] = set.rays.size();
    json["median_ms_scaled_to_full_set"] =
        rays.empty() ? 0.0 : median_ms * double(set.rays.size()) / double(rays.size());
  }
  return json;
}

}  // namespace rtaccel::bench
