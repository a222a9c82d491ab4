// One motion of the animation section, measured frame by frame.
//
// The mesh sits alone in a Scene per way of keeping its structure up to date
// ("tracks", motion_tracks.hpp): always_refit, always_rebuild and
// refit_or_rebuild at the default max_sah_growth, refit_or_rebuild at each
// other threshold of the config (for the threshold table), and, with
// Embree, its refit and its rebuild. Every frame: the motion's new positions
// go to every track (vertices_changed + commit, or Embree's buffer update +
// commit; timed), one set of diffuse rays is generated from the frame's
// exact structure (the rebuilt one) and every track traces it (up to
// config.repeat times, interleaved; the fastest run kept). On a few frames
// every track's answers are checked against naive's on the deformed mesh.
#pragma once

#include <string>

#include "bench/bench.hpp"
#include "bench/motions.hpp"
#include "bench/progress.hpp"

namespace rtaccel::bench {

// The track keys of bench.json's per-frame records.
inline constexpr const char* kRefitTrack = "refit";
inline constexpr const char* kRebuildTrack = "rebuild";
inline constexpr const char* kPolicyTrack = "policy";
inline constexpr const char* kEmbreeRefitTrack = "embree_refit";
inline constexpr const char* kEmbreeRebuildTrack = "embree_rebuild";

// The key of the refit_or_rebuild track at `max_sah_growth`: "policy" for
// the default threshold, else "growth_1.25" and so on.
std::string threshold_track(double max_sah_growth);

// The motion's entry of bench.json's "animation"."motions".
Json run_motion(const Motion& motion, const std::string& mesh_spec, const BenchConfig& config, bool embree,
                const Progress& progress);

}  // namespace rtaccel::bench
