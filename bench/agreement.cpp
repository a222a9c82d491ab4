#include "bench/agreement.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace rtaccel::bench {

const SampleAnswers* find_reference(const ReferenceAnswers& reference, gen::RayKind kind) {
  const auto found = reference.find(kind);
  return found == reference.end() ? nullptr : &found->second;
}

void compare_with_reference(Json& kind_json, const SampleAnswers& answers, const SampleAnswers* reference) {
  if (reference == nullptr) {
    kind_json["sample_hit_mismatches"] = nullptr;
    kind_json["sample_prim_mismatches"] = nullptr;
    return;
  }
  std::size_t hit_mismatches = 0, prim_mismatches = 0;
  for (std::size_t j = 0; j < answers.hit.size(); ++j) {
    if (answers.hit[j] != reference->hit[j]) {
      ++hit_mismatches;
    } else if (answers.hit[j] != 0 && answers.prim[j] != reference->prim[j]) {
      const float t0 = answers.t[j], t1 = reference->t[j];
      if (std::fabs(t0 - t1) > 1e-5f * std::max(std::fabs(t0), std::fabs(t1))) ++prim_mismatches;
    }
  }
  kind_json["sample_hit_mismatches"] = hit_mismatches;
  kind_json["sample_prim_mismatches"] = prim_mismatches;
}

}  // namespace rtaccel::bench
