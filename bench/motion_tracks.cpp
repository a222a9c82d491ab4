#include "bench/motion_tracks.hpp"

#include <algorithm>

#include "bench/clock.hpp"
#include "bench/motion_run.hpp"

namespace rtaccel::bench {
namespace {

// A track whose runs this frame took this long is timed no further.
constexpr double kSteadyTraceMs = 25.0;

// The mean of values[first, first + count).
double mean_of(const std::vector<double>& values, std::size_t first, std::size_t count) {
  double sum = 0;
  for (std::size_t i = first; i < first + count && i < values.size(); ++i) sum += values[i];
  return count == 0 ? 0.0 : sum / double(count);
}

const char* policy_name(RebuildPolicy::Mode mode) {
  switch (mode) {
    case RebuildPolicy::Mode::always_refit: return "always_refit";
    case RebuildPolicy::Mode::always_rebuild: return "always_rebuild";
    case RebuildPolicy::Mode::refit_or_rebuild: return "refit_or_rebuild";
  }
  return "unknown";
}

void read_sah(Track& track) {
  const AccelStats stats = track.scene->mesh_stats(0);
  track.sah_cost = stats.sah_cost;
  track.sah_cost_at_build = stats.sah_cost_at_build;
}

// The scene of a track: the one mesh, seen through `view`, committed.
void make_scene(Track& track, const MeshView& view, const BenchConfig& config) {
  SceneOptions options;
  options.build = config.build;
  options.build.accel = BuildOptions{}.accel;  // the scene's default structure
  options.build.threads = config.threads;
  options.rebuild = *track.policy;
  track.scene = std::make_unique<Scene>(options);
  track.scene->add_mesh(view);
  track.scene->commit();
  track.scene_tracer = std::make_unique<SceneTracer>(*track.scene);
  read_sah(track);
}

}  // namespace

const Accelerator& Track::tracer() const {
  if (embree) return *embree;
  return *scene_tracer;
}

Track rtaccel_track(const std::string& key, RebuildPolicy policy, const MeshView& view, const BenchConfig& config) {
  Track track;
  track.key = key;
  track.implementation = "rtaccel";
  track.policy = policy;
  const auto start = Clock::now();
  make_scene(track, view, config);
  track.build_ms = ms_since(start);
  return track;
}

Track following_track(const std::string& key, RebuildPolicy policy) {
  Track track;
  track.key = key;
  track.implementation = "rtaccel";
  track.policy = policy;
  track.follows_refit = true;
  return track;
}

Track embree_track(const std::string& key, EmbreeUpdate update, const TriangleMesh& rest, const BenchConfig& config) {
  Track track;
  track.key = key;
  track.implementation = "embree";
  EmbreeOptions options;
  options.quality = config.embree_quality;
  options.threads = config.threads;
  const auto start = Clock::now();
  track.embree = make_embree_moving_mesh(rest, options, update);
  track.build_ms = ms_since(start);
  return track;
}

void update_track(Track& track, const Track& refit, const MeshView& view, const std::vector<Vec3f>& positions,
                  unsigned frame, const BenchConfig& config) {
  if (track.follows_refit) {
    // What the policy's commit would do after the refit it shares with the
    // refit track: rebuild where the cost grew too much (or the refit track
    // itself had to rebuild), else nothing more.
    const bool rebuild =
        refit.rebuilt || refit.sah_cost > track.policy->max_sah_growth * refit.sah_cost_at_build;
    track.update_ms = refit.update_ms;
    track.rebuilt = rebuild;
    track.sah_cost = refit.sah_cost;
    track.sah_cost_at_build = refit.sah_cost_at_build;
    if (rebuild) {
      const auto start = Clock::now();
      make_scene(track, view, config);
      track.update_ms += ms_since(start);
      track.follows_refit = false;
      track.forked_at = frame;
    }
  } else {
    const auto start = Clock::now();
    if (track.embree) {
      track.embree->move_vertices(positions);
    } else {
      track.scene->vertices_changed(0);
      track.scene->commit();
    }
    track.update_ms = ms_since(start);
    if (track.embree) {
      track.rebuilt = track.key == kEmbreeRebuildTrack;
    } else {
      track.rebuilt = track.scene->stats().rebuilds > 0;
      read_sah(track);
    }
  }
  track.max_sah_growth = std::max(track.max_sah_growth, track.sah_growth());
  track.rebuilds += track.rebuilt ? 1 : 0;
  track.update_series.push_back(track.update_ms);
}

void trace_tracks(std::vector<Track>& tracks, const std::vector<Ray>& rays, unsigned repeat) {
  for (Track& track : tracks) {
    track.trace_ms.clear();
    track.hits.resize(rays.size());
  }
  for (unsigned run = 0; run < std::max(1u, repeat); ++run) {
    for (Track& track : tracks) {
      if (track.follows_refit) continue;
      double so_far = 0;
      for (const double ms : track.trace_ms) so_far += ms;
      if (so_far >= kSteadyTraceMs) continue;
      const auto start = Clock::now();
      track.tracer().intersect(rays, track.hits);
      track.trace_ms.push_back(ms_since(start));
    }
  }
  const Track* refit = nullptr;
  for (const Track& track : tracks) {
    if (track.key == kRefitTrack) refit = &track;
  }
  for (Track& track : tracks) {
    if (!track.follows_refit || refit == nullptr) continue;
    track.trace_ms = refit->trace_ms;
    track.hits = refit->hits;
  }
}

Json mode_json(const Track& track) {
  Json mode;
  mode["track"] = track.key;
  mode["implementation"] = track.implementation;
  if (track.policy) {
    mode["policy"] = policy_name(track.policy->mode);
    if (track.policy->mode == RebuildPolicy::Mode::refit_or_rebuild) mode["max_sah_growth"] = track.policy->max_sah_growth;
    mode["max_sah_growth_seen"] = track.max_sah_growth;
    if (track.scene) mode["bytes"] = track.scene->stats().bytes;
    // A swept threshold's track: the frame it stopped following the refit
    // track (null: it never did).
    if (track.forked_at != 0 || track.follows_refit) {
      mode["own_scene_from_frame"] = track.follows_refit ? Json() : Json(track.forked_at);
    }
  } else {
    mode["device_bytes"] = track.embree->device_bytes();
  }
  mode["build_ms"] = track.build_ms;
  mode["mean_update_ms"] = mean_of(track.update_series, 0, track.update_series.size());
  mode["mean_mrays_per_s"] = mean_of(track.mrays_series, 0, track.mrays_series.size());
  // The first and the last tenth of the frames: how the speed moved, steadier
  // than any one frame on a shared machine.
  const std::size_t tenth = std::max<std::size_t>(1, track.mrays_series.size() / 10);
  const std::size_t n = track.mrays_series.size();
  mode["early_mrays_per_s"] = mean_of(track.mrays_series, 0, std::min(tenth, n));
  mode["late_mrays_per_s"] = mean_of(track.mrays_series, n - std::min(tenth, n), std::min(tenth, n));
  mode["tenth_frames"] = std::min(tenth, n);
  mode["rebuilds"] = track.rebuilds;
  return mode;
}

}  // namespace rtaccel::bench
