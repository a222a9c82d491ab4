#include "bench/motion_run.hpp"

#include <algorithm>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "bench/agreement.hpp"
#include "bench/clock.hpp"
#include "bench/motion_tracks.hpp"
#include "bench/ray_sets.hpp"
#include "rtaccel/gen/ray_generators.hpp"

namespace rtaccel::bench {
namespace {

// Rays of each checked frame that naive traces: enough to catch a refit that
// loses a triangle, few enough to cost well under a second on 2 cores.
constexpr std::size_t kCheckedRays = 256;

// The tracks' scenes view the caller's arrays (MeshView + vertices_changed)
// rather than own a copy (update_vertices): at ec7db6f Scene::commit moves
// an owned mesh's positions into its refit and leaves the scene's copy
// empty, so the second update_vertices of an animation throws. Both ways
// copy the positions once per update (update_vertices on the call, a view
// in commit), so the figures are the same.
MeshView mesh_view(const std::vector<Vec3f>& positions, const TriangleMesh& rest) {
  MeshView view;
  view.vertices = &positions.data()->x;
  view.vertex_count = positions.size();
  view.indices = rest.indices.data()->data();
  view.triangle_count = rest.indices.size();
  return view;
}

// The frames checked against naive: the first, the last and evenly between.
std::vector<unsigned> checked_frames(unsigned frames, std::size_t wanted) {
  std::vector<unsigned> checked;
  const std::size_t n = std::min<std::size_t>(wanted, frames);
  for (std::size_t j = 0; j < n; ++j) {
    const unsigned frame = n == 1 ? frames : unsigned(1 + j * (frames - 1) / (n - 1));
    if (checked.empty() || checked.back() != frame) checked.push_back(frame);
  }
  return checked;
}

SampleAnswers sample_answers(const std::vector<Hit>& hits, const std::vector<std::size_t>& sample) {
  SampleAnswers answers;
  for (const std::size_t i : sample) {
    answers.hit.push_back(hits[i].is_hit() ? 1 : 0);
    answers.prim.push_back(hits[i].prim);
    answers.t.push_back(hits[i].t);
  }
  return answers;
}

// Every track's answers on the sample against naive's on the frame's mesh.
Json check_frame(unsigned frame, const TriangleMesh& mesh, const std::vector<Ray>& rays,
                 const std::vector<Track>& tracks, const BenchConfig& config) {
  BuildOptions naive_options = config.build;
  naive_options.accel = "naive";
  naive_options.threads = config.threads;
  const std::unique_ptr<Accelerator> naive = make_accelerator(mesh, naive_options);
  const std::vector<std::size_t> sample = sample_indices(rays.size(), kCheckedRays);
  std::vector<Ray> sample_rays;
  for (const std::size_t i : sample) sample_rays.push_back(rays[i]);
  std::vector<Hit> naive_hits(sample_rays.size());
  naive->intersect(sample_rays, naive_hits);
  std::vector<std::size_t> all(sample.size());
  for (std::size_t j = 0; j < all.size(); ++j) all[j] = j;
  const SampleAnswers reference = sample_answers(naive_hits, all);

  Json check;
  check["frame"] = frame;
  check["sample_rays"] = sample.size();
  std::size_t hits = 0;
  for (const std::uint8_t hit : reference.hit) hits += hit;
  check["naive_hits"] = hits;
  for (const Track& track : tracks) {
    Json figures;
    compare_with_reference(figures, sample_answers(track.hits, sample), &reference);
    check[track.key] = figures;
  }
  return check;
}

}  // namespace

std::string threshold_track(double max_sah_growth) {
  if (max_sah_growth == RebuildPolicy{}.max_sah_growth) return kPolicyTrack;
  std::ostringstream key;
  key << "growth_" << max_sah_growth;
  return key.str();
}

Json run_motion(const Motion& motion, const std::string& mesh_spec, const BenchConfig& config, bool embree,
                const Progress& progress) {
  const AnimationConfig& animation = config.animation;
  const TriangleMesh& rest = motion.rest;
  // The frame's positions, which every rtaccel track's scene views; never
  // reallocated (every frame has as many vertices).
  std::vector<Vec3f> positions = rest.positions;
  const MeshView view = mesh_view(positions, rest);
  progress.say("rtaccel", "build");
  std::vector<Track> tracks;
  RebuildPolicy refit, rebuild, policy;
  refit.mode = RebuildPolicy::Mode::always_refit;
  rebuild.mode = RebuildPolicy::Mode::always_rebuild;
  tracks.push_back(rtaccel_track(kRefitTrack, refit, view, config));
  tracks.push_back(rtaccel_track(kRebuildTrack, rebuild, view, config));
  tracks.push_back(rtaccel_track(kPolicyTrack, policy, view, config));
  for (const double threshold : animation.thresholds) {
    const std::string key = threshold_track(threshold);
    if (key == kPolicyTrack) continue;
    RebuildPolicy swept;
    swept.max_sah_growth = threshold;
    tracks.push_back(following_track(key, swept));
  }
  if (embree) {
    progress.say("embree", "build");
    tracks.push_back(embree_track(kEmbreeRefitTrack, EmbreeUpdate::refit, rest, config));
    tracks.push_back(embree_track(kEmbreeRebuildTrack, EmbreeUpdate::rebuild, rest, config));
  }
  // tracks[0] is the refit track (the one the swept thresholds follow);
  // tracks[1], rebuilt every frame, generates the rays.
  const Track& exact = tracks[1];

  gen::RayOptions ray_options;
  ray_options.width = animation.width;
  ray_options.height = animation.height;
  ray_options.seed = config.seed;  // the same random numbers every frame: frames differ by their geometry only
  const std::vector<unsigned> checked = checked_frames(animation.frames, animation.checked_frames);

  TriangleMesh frame_mesh = rest;
  Json per_frame = Json::array();
  Json agreement = Json::array();
  for (unsigned frame = 1; frame <= animation.frames; ++frame) {
    if (frame == 1 || frame % 10 == 0) progress.say("-", "frame " + std::to_string(frame));
    const double t = double(frame) / double(animation.frames);
    motion.positions(t, positions);
    if (&positions.data()->x != view.vertices) throw std::logic_error("animation: the viewed positions moved");
    for (Track& track : tracks) update_track(track, tracks[0], view, positions, frame, config);

    frame_mesh.positions = positions;
    const std::vector<Ray> rays = gen::generate_rays(gen::RayKind::diffuse, frame_mesh, exact.tracer(), ray_options);
    trace_tracks(tracks, rays, animation.repeat);

    Json record;
    record["frame"] = frame;
    record["t"] = t;
    for (Track& track : tracks) {
      // The fastest run: a frame's few short runs on a shared machine are
      // only ever slowed down by the machine, never sped up.
      const double trace_ms = track.trace_ms.empty() ? 0.0 : *std::min_element(track.trace_ms.begin(), track.trace_ms.end());
      const double mrays = trace_ms > 0 ? double(rays.size()) / (trace_ms * 1e3) : 0.0;
      track.mrays_series.push_back(mrays);
      Json figures;
      figures["update_ms"] = track.update_ms;
      figures["trace_ms"] = trace_ms;
      figures["runs"] = track.trace_ms.size();
      figures["mrays_per_s"] = mrays;
      figures["rebuilt"] = track.rebuilt;
      if (!track.embree) figures["sah_growth"] = track.sah_growth();
      if (track.follows_refit) figures["follows_refit"] = true;
      record[track.key] = figures;
    }
    per_frame.push_back(std::move(record));
    if (std::find(checked.begin(), checked.end(), frame) != checked.end()) {
      progress.say("naive", "check frame " + std::to_string(frame));
      agreement.push_back(check_frame(frame, frame_mesh, rays, tracks, config));
    }
  }

  Json entry;
  entry["motion"] = motion.name;
  entry["mesh"] = mesh_spec;
  entry["triangles"] = rest.triangle_count();
  entry["vertices"] = rest.positions.size();
  entry["accel"] = BuildOptions{}.accel;
  entry["embree_quality"] = config.embree_quality;
  entry["frames"] = animation.frames;
  entry["ray_kind"] = "diffuse";
  entry["rays_per_frame"] = std::size_t(animation.width) * animation.height;
  entry["repeat"] = std::max(1u, animation.repeat);
  Json modes = Json::array();
  for (const Track& track : tracks) modes.push_back(mode_json(track));
  entry["modes"] = std::move(modes);
  entry["per_frame"] = std::move(per_frame);
  entry["agreement"] = std::move(agreement);
  return entry;
}

}  // namespace rtaccel::bench
