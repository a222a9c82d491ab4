#include "bench/goal_probe.hpp"

#include <algorithm>
#include <limits>
#include <span>

#include "bench/interleaved_timing.hpp"

namespace rtaccel::bench {
namespace {

constexpr std::size_t kProbeBlocks = 4;
constexpr std::size_t kProbeAlignment = 256;  // a task's rays: packets and streams see whole tasks

std::vector<Ray> gather(std::span<const Ray> rays, const std::vector<std::pair<std::size_t, std::size_t>>& blocks) {
  std::vector<Ray> subset;
  for (const auto& [begin, end] : blocks) {
    subset.insert(subset.end(), rays.begin() + std::ptrdiff_t(begin), rays.begin() + std::ptrdiff_t(end));
  }
  return subset;
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> probe_blocks(std::size_t count, std::size_t wanted) {
  if (count <= wanted || wanted == 0) return {{0, count}};
  std::size_t block = wanted / kProbeBlocks;
  if (block >= kProbeAlignment) block -= block % kProbeAlignment;
  block = std::max<std::size_t>(block, 1);
  std::vector<std::pair<std::size_t, std::size_t>> blocks;
  for (std::size_t b = 0; b < kProbeBlocks; ++b) {
    const std::size_t centre = (2 * b + 1) * count / (2 * kProbeBlocks);
    std::size_t begin = centre > block / 2 ? centre - block / 2 : 0;
    begin -= begin % std::min(kProbeAlignment, block);
    begin = std::min(begin, count - block);
    if (!blocks.empty()) begin = std::max(begin, blocks.back().second);  // never overlapping
    const std::size_t end = std::min(count, begin + block);
    if (begin < end) blocks.emplace_back(begin, end);
  }
  return blocks;
}

FormChoice probe_forms(const RaySet& set, const EmbreeCandidates& one_thread, const GoalConfig& goal,
                       const Progress& progress) {
  const std::vector<Ray> subset = gather(set.rays, probe_blocks(set.rays.size(), goal.probe_rays));
  std::vector<const Accelerator*> probed;
  for (const std::vector<EmbreeCandidate>& candidates : one_thread.variant) {
    for (const EmbreeCandidate& candidate : candidates) probed.push_back(candidate.tracer.get());
  }
  progress.say("goal embree forms", std::string("probe ") + gen::to_string(set.kind));
  const std::vector<TimedRuns> runs = time_interleaved(probed, subset, is_closest_hit(set.kind), goal.probe_runs,
                                                       std::numeric_limits<double>::infinity(), {});
  FormChoice choice;
  std::size_t offset = 0;
  for (int v = 0; v < 2; ++v) {
    const std::vector<EmbreeCandidate>& candidates = one_thread.variant[v];
    if (candidates.empty()) continue;
    const auto rate = [&](std::size_t c) { return best_mrays_per_s(runs[offset + c], subset.size()); };
    std::vector<std::size_t> ranked(candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      ranked[c] = c;
      choice.probed[v].push_back({{"device_config", candidates[c].device_config},
                                  {"query", to_string(candidates[c].query)},
                                  {"probe_mrays_per_s", rate(c)}});
    }
    std::stable_sort(ranked.begin(), ranked.end(), [&](std::size_t a, std::size_t b) { return rate(a) > rate(b); });
    const std::size_t kept = std::min<std::size_t>(std::max(1u, goal.probe_keep), ranked.size());
    choice.measured[v].assign(ranked.begin(), ranked.begin() + std::ptrdiff_t(kept));
    const auto single = std::find_if(ranked.begin(), ranked.end(),
                                     [&](std::size_t c) { return candidates[c].query == EmbreeQuery::single; });
    if (single != ranked.end() &&
        std::find(choice.measured[v].begin(), choice.measured[v].end(), *single) == choice.measured[v].end()) {
      choice.measured[v].push_back(*single);
    }
    offset += candidates.size();
  }
  return choice;
}

FormChoice every_form(const EmbreeCandidates& candidates) {
  FormChoice choice;
  for (int v = 0; v < 2; ++v) {
    for (std::size_t c = 0; c < candidates.variant[v].size(); ++c) choice.measured[v].push_back(c);
  }
  return choice;
}

}  // namespace rtaccel::bench
