#include "bench/agreement.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace rtaccel::bench {

SampleAnswers closest_hit_answers(std::span<const Hit> hits, std::span<const std::size_t> sample_index) {
  SampleAnswers answers;
  answers.hit.reserve(sample_index.size());
  answers.prim.reserve(sample_index.size());
  answers.t.reserve(sample_index.size());
  for (std::size_t i : sample_index) {
    answers.hit.push_back(hits[i].is_hit() ? 1 : 0);
    answers.prim.push_back(hits[i].prim);
    answers.t.push_back(hits[i].t);
  }
  return answers;
}

SampleAnswers any_hit_answers(std::span<const std::uint8_t> occluded, std::span<const std::size_t> sample_index) {
  SampleAnswers answers;
  answers.hit.reserve(sample_index.size());
  for (std::size_t i : sample_index) answers.hit.push_back(occluded[i]);
  answers.prim.assign(sample_index.size(), kInvalidPrim);
  answers.t.assign(sample_index.size(), 0.0f);
  return answers;
}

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
