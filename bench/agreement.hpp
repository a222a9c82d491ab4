// The agreement check: every structure's answers on the sample rays against
// naive's, which tests every triangle and so cannot miss one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "bench/bench.hpp"

namespace rtaccel::bench {

// One structure's answers on the sample rays of one set (prim and t: closest
// hit only).
struct SampleAnswers {
  std::vector<std::uint8_t> hit;
  std::vector<std::uint32_t> prim;
  std::vector<float> t;
};

// The answers of a whole set's trace on its sample rays: ray
// sample_index[j] gives answer j.
SampleAnswers closest_hit_answers(std::span<const Hit> hits, std::span<const std::size_t> sample_index);
SampleAnswers any_hit_answers(std::span<const std::uint8_t> occluded, std::span<const std::size_t> sample_index);

// naive's answers per ray kind, when naive runs.
using ReferenceAnswers = std::map<gen::RayKind, SampleAnswers>;

// The reference for `kind`; nullptr when there is none.
const SampleAnswers* find_reference(const ReferenceAnswers& reference, gen::RayKind kind);

// Writes sample_hit_mismatches and sample_prim_mismatches into kind_json
// (null without a reference): hit versus miss, and (closest hit) a different
// triangle at a different distance (the same t is a tie between triangles
// sharing the hit point, where either answer is right).
void compare_with_reference(Json& kind_json, const SampleAnswers& answers, const SampleAnswers* reference);

}  // namespace rtaccel::bench
