#include "bench/ratios.hpp"

#include "bench/statistics.hpp"

namespace rtaccel::bench {

void add_ratios(Json& results, const std::vector<RaySet>& sets) {
  const Json* naive = nullptr;
  const Json* embree = nullptr;
  for (const Json& entry : results) {
    if (entry["accel"] == "naive") naive = &entry;
    if (entry["accel"] == "embree") embree = &entry;
  }
  auto rate = [](const Json* entry, const char* kind) -> double {
    return entry != nullptr ? (*entry)["rays"][kind]["mrays_per_s"].get<double>() : 0.0;
  };
  for (Json& entry : results) {
    std::vector<double> over_naive, to_embree;
    for (const RaySet& set : sets) {
      const char* kind = gen::to_string(set.kind);
      Json& kind_json = entry["rays"][kind];
      const double mine = kind_json["mrays_per_s"].get<double>();
      const double naive_rate = rate(naive, kind), embree_rate = rate(embree, kind);
      kind_json["speedup_over_naive"] = naive_rate > 0 ? Json(mine / naive_rate) : Json(nullptr);
      kind_json["relative_to_embree"] = embree_rate > 0 ? Json(mine / embree_rate) : Json(nullptr);
      if (naive_rate > 0) over_naive.push_back(mine / naive_rate);
      if (embree_rate > 0) to_embree.push_back(mine / embree_rate);
    }
    entry["speedup_over_naive"] = over_naive.empty() ? Json(nullptr) : Json(geometric_mean(over_naive));
    entry["relative_to_embree"] = to_embree.empty() ? Json(nullptr) : Json(geometric_mean(to_embree));
  }
}

}  // namespace rtaccel::bench
