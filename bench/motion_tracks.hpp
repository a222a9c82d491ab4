// The tracks of a motion (motion_run.hpp): each one way of keeping the
// mesh's structure up to date, with its figures for the current frame and
// over the frames.
//
// The swept thresholds' tracks start by following the refit-only track:
// refit_or_rebuild at max_sah_growth g does exactly what always_refit does
// (the same tree, refitted to the same positions) until the first frame
// where the refitted SAH cost exceeds g times its cost at the build; there
// it rebuilds. So such a track takes the refit track's figures until that
// frame and only then gets a scene of its own, built at that frame's
// positions (its update time there: the refit's plus the build's), which it
// refits or rebuilds by its policy from then on. Exact, and it spares the
// run a scene per threshold during the frames where nothing tells them apart.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/embree_dynamic.hpp"
#include "bench/scene_tracer.hpp"

namespace rtaccel::bench {

struct Track {
  std::string key;
  std::string implementation;           // "rtaccel" or "embree"
  std::optional<RebuildPolicy> policy;  // rtaccel
  std::unique_ptr<Scene> scene;         // null while following the refit track
  std::unique_ptr<SceneTracer> scene_tracer;
  std::unique_ptr<EmbreeMovingMesh> embree;
  bool follows_refit = false;
  unsigned forked_at = 0;  // the frame it got its own scene (0: from the start, or never)
  double build_ms = 0;     // of its first structure
  // This frame.
  double update_ms = 0;
  bool rebuilt = false;
  double sah_cost = 0, sah_cost_at_build = 0;  // rtaccel
  std::vector<double> trace_ms;
  std::vector<Hit> hits;
  // Over the frames.
  std::vector<double> update_series, mrays_series;
  std::size_t rebuilds = 0;
  double max_sah_growth = 0;

  double sah_growth() const { return sah_cost_at_build > 0 ? sah_cost / sah_cost_at_build : 0.0; }
  const Accelerator& tracer() const;
};

// A scene of the one mesh (the caller's positions, seen through `view`),
// committed.
Track rtaccel_track(const std::string& key, RebuildPolicy policy, const MeshView& view, const BenchConfig& config);
// A refit_or_rebuild track that follows the refit track for now.
Track following_track(const std::string& key, RebuildPolicy policy);
Track embree_track(const std::string& key, EmbreeUpdate update, const TriangleMesh& rest, const BenchConfig& config);

// The frame's update of `track` to the positions `view` sees (for Embree:
// `positions`), timed; `refit` is the refit-only track, already updated
// this frame, which a following track copies or forks from.
void update_track(Track& track, const Track& refit, const MeshView& view, const std::vector<Vec3f>& positions,
                  unsigned frame, const BenchConfig& config);

// Every track traces `rays` up to `repeat` times, interleaved so that a slow
// moment of a shared machine does not fall on one track alone; a track whose
// runs already took 25 ms this frame is not run again (one long run is
// steady enough). Following tracks take the refit track's times and hits.
void trace_tracks(std::vector<Track>& tracks, const std::vector<Ray>& rays, unsigned repeat);

// The track's "modes" entry: its policy, build ms, mean update ms and
// Mrays/s, the mean Mrays/s of the first and the last tenth of the frames,
// rebuilds, bytes.
Json mode_json(const Track& track);

}  // namespace rtaccel::bench
