// Embree 3 measured on the same rays as rtaccel's structures, once per device
// config (default, and isa=avx2 where config.embree_both_isas); the faster is
// reported, because Embree's default ISA is not always its fastest here.
#pragma once

#include <cstddef>
#include <vector>

#include "bench/agreement.hpp"
#include "bench/bench.hpp"
#include "bench/progress.hpp"
#include "bench/ray_sets.hpp"

namespace rtaccel::bench {

// The results entry of the faster device config, with every config tried (or
// its error) under device_configs_tried; null when every one failed.
Json run_embree(const TriangleMesh& mesh, const std::vector<RaySet>& sets, const std::vector<std::size_t>& sample_index,
                const ReferenceAnswers& reference, const BenchConfig& config, const Progress& progress);

}  // namespace rtaccel::bench
