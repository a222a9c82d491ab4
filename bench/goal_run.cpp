#include "bench/goal_run.hpp"

#include <algorithm>
#include <exception>
#include <memory>

#include "bench/clock.hpp"
#include "bench/embree_tracer.hpp"
#include "bench/goal_cell.hpp"
#include "bench/goal_probe.hpp"
#include "bench/one_ray_per_call.hpp"

namespace rtaccel::bench {
namespace {

// One Embree scene of the goal: a device config, plain or robust.
struct EmbreeBuild {
  std::string device_config;  // "default" or "isa=avx2"
  bool robust = false;
  std::shared_ptr<const EmbreeScene> scene;  // null when the build failed
};

// The goal's Embree scenes: every device, plain and then robust, at the
// goal's build quality; builds_json gets each one's build time and the forms
// its device lacks, or its error (its scene then stays null).
std::vector<EmbreeBuild> build_embree_scenes(const TriangleMesh& mesh, const BenchConfig& config,
                                             const Progress& progress, Json& builds_json) {
  std::vector<std::string> device_configs = {""};
  if (config.embree_both_isas) device_configs.push_back("isa=avx2");
  std::vector<bool> modes = {false};
  if (config.goal.robust) modes.push_back(true);
  std::vector<EmbreeBuild> builds;
  builds_json = Json::array();
  for (bool robust : modes) {
    for (const std::string& device_config : device_configs) {
      EmbreeBuild build;
      build.device_config = device_config.empty() ? "default" : device_config;
      build.robust = robust;
      Json json;
      json["device_config"] = build.device_config;
      json["robust"] = robust;
      json["build_quality"] = config.goal.embree_quality;
      try {
        progress.say("goal embree " + build.device_config + (robust ? " robust" : ""), "build");
        EmbreeOptions options;
        options.device_config = device_config;
        options.quality = config.goal.embree_quality;
        options.robust = robust;
        options.threads = config.threads;
        const auto start = Clock::now();
        build.scene = make_embree_scene(mesh, options);
        json["build_ms"] = ms_since(start);
        Json lacks = Json::array();
        for (EmbreeQuery query : all_embree_queries()) {
          if (!build.scene->supports(query)) lacks.push_back(to_string(query));
        }
        json["lacks"] = lacks;
      } catch (const std::exception& e) {
        json["error"] = e.what();
      }
      builds_json.push_back(json);
      builds.push_back(std::move(build));
    }
  }
  return builds;
}

// Every form every built device runs natively, plain and robust, on `threads`.
EmbreeCandidates candidates(const std::vector<EmbreeBuild>& builds, unsigned threads) {
  EmbreeCandidates made;
  for (const EmbreeBuild& build : builds) {
    if (!build.scene) continue;
    for (EmbreeQuery query : all_embree_queries()) {
      if (!build.scene->supports(query)) continue;
      made.variant[build.robust ? 1 : 0].push_back(
          {build.device_config, query, embree_accelerator(build.scene, query, threads)});
    }
  }
  return made;
}

}  // namespace

bool goal_wanted(const BenchConfig& config, const std::vector<std::string>& accels, bool embree) {
  const GoalConfig& goal = config.goal;
  const bool wanted = goal.enabled.value_or(embree && std::find(accels.begin(), accels.end(), goal.accel) != accels.end());
  if (!wanted) return false;
  if (!embree_available()) throw InvalidOptions("the goal table needs Embree 3, which this rtaccel was built without");
  const std::vector<std::string> registered = accelerator_names();
  if (std::find(registered.begin(), registered.end(), goal.accel) == registered.end()) {
    throw InvalidOptions("the goal table's structure \"" + goal.accel + "\" is not registered");
  }
  if (std::find(goal.threads.begin(), goal.threads.end(), 0u) != goal.threads.end()) {
    throw InvalidOptions("the goal table's thread counts must be at least 1");
  }
  if (goal.probe_runs == 0 || goal.repeat == 0) throw InvalidOptions("the goal table needs at least one run");
  return true;
}

Json run_goal(const TriangleMesh& mesh, const SceneRays& rays, const ReferenceAnswers& reference,
              const Accelerator* run_accel, const RunContext& context) {
  const auto goal_start = Clock::now();
  const BenchConfig& config = context.config;
  const GoalConfig& goal = config.goal;
  Json out;
  out["accel"] = goal.accel;
  const std::vector<EmbreeBuild> builds = build_embree_scenes(mesh, config, context.progress, out["embree_builds"]);

  // Which forms each ray set's cells measure: the probe's choice (on one
  // thread, for every thread count) or every form.
  std::vector<FormChoice> choices;
  const EmbreeCandidates probe_candidates = candidates(builds, 1);
  for (const RaySet& set : rays.sets) {
    choices.push_back(goal.forms == GoalConfig::Forms::all ? every_form(probe_candidates)
                                                           : probe_forms(set, probe_candidates, goal, context.progress));
  }

  out["accel_builds"] = Json::array();
  out["cells"] = Json::array();
  for (unsigned threads : goal.threads) {
    std::unique_ptr<Accelerator> own;
    const Accelerator* batch = run_accel;
    if (batch == nullptr || threads != context.threads) {
      context.progress.say(goal.accel + ", " + std::to_string(threads) + " threads", "build");
      BuildOptions build = config.build;
      build.accel = goal.accel;
      build.threads = threads;
      const auto start = Clock::now();
      own = make_accelerator(mesh, build);
      out["accel_builds"].push_back({{"threads", threads}, {"build_ms", ms_since(start)}});
      batch = own.get();
    }
    const OneRayPerCall single(*batch, threads);
    const EmbreeCandidates embree = candidates(builds, threads);
    const GoalTracers tracers{threads, batch, &single, &embree};
    for (std::size_t s = 0; s < rays.sets.size(); ++s) {
      const RaySet& set = rays.sets[s];
      out["cells"].push_back(measure_goal_cell(set, rays.sample_index, find_reference(reference, set.kind), tracers,
                                               choices[s], config, context.progress));
    }
  }
  out["goal_ms"] = ms_since(goal_start);
  return out;
}

}  // namespace rtaccel::bench
