#include "bench/interleaved_timing.hpp"

#include <algorithm>
#include <cstdint>

#include "bench/clock.hpp"
#include "bench/statistics.hpp"

namespace rtaccel::bench {

std::vector<TimedRuns> time_interleaved(std::span<const Accelerator* const> tracers, std::span<const Ray> rays,
                                        bool closest, unsigned rounds, double budget_ms,
                                        std::span<const std::size_t> sample_index) {
  const std::size_t n = tracers.size();
  std::vector<TimedRuns> timed(n);
  std::vector<double> total_ms(n, 0.0);
  std::vector<bool> done(n, false);
  std::vector<Hit> hits(closest ? rays.size() : 0);
  std::vector<std::uint8_t> occluded(closest ? 0 : rays.size());
  for (unsigned round = 0; round < std::max(1u, rounds); ++round) {
    for (std::size_t step = 0; step < n; ++step) {
      const std::size_t k = (round + step) % n;
      if (done[k]) continue;
      const auto start = Clock::now();
      if (closest) {
        tracers[k]->intersect(rays, hits);
      } else {
        tracers[k]->occluded(rays, occluded);
      }
      const double ms = ms_since(start);
      TimedRuns& runs = timed[k];
      if (runs.times_ms.empty()) {
        runs.answers = closest ? closest_hit_answers(hits, sample_index) : any_hit_answers(occluded, sample_index);
        runs.hits = closest ? std::size_t(std::count_if(hits.begin(), hits.end(), [](const Hit& h) { return h.is_hit(); }))
                            : std::size_t(std::count_if(occluded.begin(), occluded.end(), [](std::uint8_t o) { return o != 0; }));
      }
      runs.times_ms.push_back(ms);
      total_ms[k] += ms;
      if (total_ms[k] + ms > budget_ms) done[k] = true;
    }
  }
  return timed;
}

double median_mrays_per_s(const TimedRuns& runs, std::size_t rays) {
  const double ms = median(runs.times_ms);
  return ms > 0 ? double(rays) / (ms * 1e3) : 0.0;
}

double best_mrays_per_s(const TimedRuns& runs, std::size_t rays) {
  if (runs.times_ms.empty()) return 0.0;
  const double ms = *std::min_element(runs.times_ms.begin(), runs.times_ms.end());
  return ms > 0 ? double(rays) / (ms * 1e3) : 0.0;
}

}  // namespace rtaccel::bench
