#include "bench/embree_run.hpp"

#include <exception>
#include <memory>
#include <string>

#include "bench/clock.hpp"
#include "bench/embree_tracer.hpp"
#include "bench/statistics.hpp"
#include "bench/timing_loop.hpp"

namespace rtaccel::bench {

Json run_embree(const TriangleMesh& mesh, const std::vector<RaySet>& sets, const std::vector<std::size_t>& sample_index,
                const ReferenceAnswers& reference, const BenchConfig& config, const Progress& progress) {
  std::vector<std::string> device_configs = {""};
  if (config.embree_both_isas) device_configs.push_back("isa=avx2");
  Json best;
  double best_score = -1;
  Json tried = Json::array();
  for (const std::string& device_config : device_configs) {
    const std::string label = device_config.empty() ? "default" : device_config;
    Json attempt;
    attempt["device_config"] = label;
    try {
      progress.say("embree " + label, "build");
      EmbreeOptions options;
      options.device_config = device_config;
      options.quality = config.embree_quality;
      options.threads = config.threads;
      const auto start = Clock::now();
      const std::unique_ptr<Accelerator> tracer = make_embree_tracer(mesh, options);
      const double build_ms = ms_since(start);

      Json entry;
      entry["accel"] = "embree";
      entry["implementation"] = "embree";
      entry["sampled"] = false;
      entry["device_config"] = label;
      entry["build_quality"] = config.embree_quality;
      entry["robust"] = options.robust;
      entry["build_ms"] = build_ms;
      Json stats;
      stats["triangles"] = tracer->stats().triangles;
      stats["valid_triangles"] = tracer->stats().valid_triangles;
      entry["stats"] = stats;
      std::vector<double> rates;
      for (const RaySet& set : sets) {
        const char* kind = gen::to_string(set.kind);
        progress.say("embree " + label, std::string("trace ") + kind);
        SampleAnswers answers;
        Json kind_json = trace_set(*tracer, set, false, config, sample_index, answers);
        compare_with_reference(kind_json, answers, find_reference(reference, set.kind));
        rates.push_back(kind_json["mrays_per_s"].get<double>());
        entry["rays"][kind] = kind_json;
      }
      const double score = geometric_mean(rates);
      attempt["build_ms"] = build_ms;
      attempt["mrays_per_s_geomean"] = score;
      for (const RaySet& set : sets) {
        const char* kind = gen::to_string(set.kind);
        attempt["mrays_per_s"][kind] = entry["rays"][kind]["mrays_per_s"];
      }
      if (score > best_score) {
        best_score = score;
        best = entry;
      }
    } catch (const std::exception& e) {
      attempt["error"] = e.what();
    }
    tried.push_back(attempt);
  }
  if (best.is_null()) return best;
  best["device_configs_tried"] = tried;
  return best;
}

}  // namespace rtaccel::bench
