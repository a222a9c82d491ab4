// rtaccel bench: every acceleration structure (and Embree 3, where built) on
// the same scenes and the same rays, measured in one run.
//
// run_bench() produces one JSON document holding every figure; the terminal
// table (format_table) and report.md (write_report) are both rendered from
// it, so the three never disagree. See docs/bench.md for the measurements.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/gen/ray_generators.hpp"

namespace rtaccel::bench {

using Json = nlohmann::ordered_json;

// The animation section (animation.hpp): a mesh deformed over frames and
// kept up to date by refitting, rebuilding or the Scene's policy, and a
// forest of instances that move. See docs/bench.md, "Animation".
struct AnimationConfig {
  // nullopt: run when the scenes and accelerators are the defaults (plain
  // `rtaccel bench`, `--quick`): the section measures neither.
  std::optional<bool> enabled;
  std::vector<std::string> motions = {"twist", "explode"};  // see motions.hpp
  // A scene spec or mesh file; empty: armadillo.off, else bunny00.off in the
  // mesh folder, else sphere:50 (50,000 triangles).
  std::string mesh;
  unsigned frames = 100;
  unsigned width = 64, height = 64;  // diffuse rays per frame
  unsigned repeat = 3;               // timed traces per frame and structure at most (the fastest kept)
  // refit_or_rebuild's max_sah_growth values run beside the default one; the
  // threshold table charges each its update time plus ray_budget rays per
  // frame at the Mrays/s it measured.
  std::vector<double> thresholds = {1.1, 1.25, 1.5, 2.0, 3.0};
  double ray_budget = 1 << 20;
  std::size_t checked_frames = 3;  // frames checked against naive: the first, the last, evenly between
  // The forest: instances of the real meshes (three procedural spheres
  // where none is found) on a square of ground, all moving every frame.
  std::size_t forest_instances = 10000;
  unsigned forest_frames = 4;
  unsigned forest_width = 128, forest_height = 128;  // rays per kind
  std::vector<std::string> forest_meshes;            // empty: the real meshes found, else spheres
};

// `--quick`'s animation: one motion on a small mesh over a few frames and a
// small forest of small meshes, a few seconds in all.
AnimationConfig quick_animation_config();

// The goal table (goal_run.hpp): rtaccel's default structure through its
// batch queries and one ray per call against Embree at its best (build
// quality high, the fastest of its query forms and ISAs per cell), and
// against Embree's robust mode. See docs/bench.md, "Goal table".
struct GoalConfig {
  // nullopt: run wherever both `accel` and Embree are measured.
  std::optional<bool> enabled;
  std::string accel = "bvh8";
  // Thread counts of the cells; empty: the run's thread count only.
  std::vector<unsigned> threads;
  // How Embree's best form is found per cell. probe: every form and ISA
  // traces a subset of the rays (probe_rays, in four contiguous blocks) on
  // one thread, ranked by the fastest of probe_runs interleaved runs for
  // every thread count, and only the probe_keep fastest and rtcIntersect1
  // are measured on the whole set (two: where forms are close a probe on a
  // shared machine ranks them either way). all: every form and ISA is
  // measured on the whole set on the cell's thread count.
  enum class Forms { probe, all };
  Forms forms = Forms::probe;
  std::size_t probe_rays = 8192;
  unsigned probe_runs = 3;
  unsigned probe_keep = 2;
  // Interleaved runs of every contender on the whole set (the median is
  // reported); fewer where config.max_seconds_per_kind runs out, as for the
  // bench's other timings.
  unsigned repeat = 3;
  std::string embree_quality = "high";
  bool robust = true;  // also Embree with RTC_SCENE_FLAG_ROBUST
  // What the issue asks of `accel` on every cell: batch / Embree's best and
  // one ray per call / rtcIntersect1.
  double batch_target = 1.2;
  double single_target = 1.0;
};

// The builders section (builder_run.hpp): off unless asked for.
struct BuildersConfig {
  bool enabled = false;
  std::vector<unsigned> threads = {1, 2};  // build thread counts
  unsigned repeat = 3;                     // builds per contender and thread count (the median is reported)
  gen::RayKind kind = gen::RayKind::diffuse;  // traced on the run's thread count, the median of `repeat`
};

struct BenchConfig {
  // Scene specs or mesh files; empty: default_scenes(quick, mesh_dir).
  std::vector<std::string> scenes;
  // Accelerator names (accelerator_names(), plus "embree"); empty: all of
  // them, Embree included when built.
  std::vector<std::string> accels;
  std::vector<gen::RayKind> ray_kinds = {gen::RayKind::primary, gen::RayKind::diffuse, gen::RayKind::shadow};
  unsigned width = 256;  // rays per kind: width * height (and the pictures' size)
  unsigned height = 256;
  unsigned threads = 0;  // 0: all hardware threads
  unsigned repeat = 5;   // timed runs per ray kind; the median is reported
  // A ray kind is run fewer than `repeat` times when its runs so far took
  // longer than this in total (at least one run always happens).
  double max_seconds_per_kind = 2.0;
  // naive traces an evenly spaced sample of each ray set: naive_sample rays,
  // or fewer (but at least 64) where that would exceed naive_max_tests
  // triangle tests per ray set (0: no limit). The default limit keeps the
  // full 1,000 rays up to 250,000 triangles and 250 rays at 1M triangles,
  // where naive would otherwise take most of the run.
  std::size_t naive_sample = 1000;
  double naive_max_tests = 2.5e8;
  std::uint64_t seed = 1;
  bool quick = false;  // only changes the default scenes (see default_scenes)
  std::filesystem::path out_dir = "out";
  std::filesystem::path mesh_dir;  // real meshes; empty: $RTACCEL_MESH_DIR or ./cache/meshes
  bool write_files = true;         // bench.json, report.md and the pictures under out_dir
  std::string embree_quality = "medium";
  bool embree_both_isas = true;    // also try "isa=avx2" and report the faster device
  BuildOptions build;              // builder options (accel and threads are set per run)
  AnimationConfig animation;
  GoalConfig goal;
  BuildersConfig builders;
  // Progress lines ("bench: [1/3] uniform:1000 | bvh-sah | build") go here;
  // nullptr: quiet.
  std::ostream* progress = nullptr;
};

// The real meshes the bench looks for, in this order.
inline const std::vector<std::string> kRealMeshes = {"bunny00.off", "armadillo.off", "refined_elephant.off"};

// $RTACCEL_MESH_DIR, or ./cache/meshes.
std::filesystem::path default_mesh_dir();

// uniform:1000000, clustered:1000000, then every real mesh found in mesh_dir
// or, when none is there, the procedural sphere (1,003,520 triangles). quick:
// uniform:50000, clustered:50000, and the first real mesh found or
// sphere:50 (50,000 triangles).
std::vector<std::string> default_scenes(bool quick, const std::filesystem::path& mesh_dir);

// A scene spec (uniform:N, clustered:N, sphere[:S]) or a mesh file.
TriangleMesh load_scene(const std::string& spec);

// A file-name-safe short name: "uniform:1000" -> "uniform-1000",
// "cache/meshes/bunny00.off" -> "bunny00".
std::string scene_file_name(const std::string& spec);

// Runs the benchmark; writes bench.json, report.md and images/ into out_dir
// when write_files. Throws rtaccel::InvalidOptions (unknown accelerator, bad
// option), std::invalid_argument (bad scene spec) or rtaccel::io::IoError.
Json run_bench(const BenchConfig& config);

// The terminal tables for a run_bench() result.
std::string format_table(const Json& result);

// report.md for a run_bench() result: tables, findings and the pictures
// (paths relative to the report).
std::string format_report(const Json& result);

// True when progress lines should be shown: stderr is a terminal and the CI
// environment variable is not set.
bool progress_wanted();

}  // namespace rtaccel::bench
