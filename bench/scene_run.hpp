// One scene of a bench run: every structure built and traced on the scene's
// rays, then Embree, the ratios and the pictures.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/progress.hpp"

namespace rtaccel::bench {

// What every scene of a run shares.
struct RunContext {
  const BenchConfig& config;
  std::vector<std::string> accels;  // rtaccel structures, naive first
  bool embree = false;
  Progress progress;
  std::filesystem::path images_dir;  // empty: no pictures
  unsigned threads = 1;              // config.threads resolved (0: the hardware's)
  bool goal = false;                 // the goal table runs (goal_run.hpp)
};

struct LoadedScene {
  std::string spec;
  std::string name;  // for file names; unique within the run
  TriangleMesh mesh;
  double load_ms = 0;
};

// The scene's entry of bench.json's "scenes".
Json run_scene(const LoadedScene& loaded, const RunContext& context);

}  // namespace rtaccel::bench
