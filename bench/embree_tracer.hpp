// Intel Embree 3 behind rtaccel's Accelerator interface, so the bench traces
// it exactly like its own structures: the same mesh (its valid triangles, hit
// indices mapped back to the mesh's order), the same rays, rtcIntersect1 /
// rtcOccluded1 per ray, batches split over a oneTBB arena of the same number
// of threads with the same grain as rtaccel's batches.
//
// Compiled only when CMake finds Embree 3 (RTACCEL_HAVE_EMBREE); the header
// itself needs no Embree.
#pragma once

#include <memory>
#include <string>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::bench {

struct EmbreeOptions {
  // rtcNewDevice configuration, e.g. "" (Embree picks the best ISA it was
  // compiled for) or "isa=avx2". "threads=N" is added for threads != 0.
  std::string device_config;
  std::string quality = "medium";  // build quality: low, medium or high
  bool robust = false;             // RTC_SCENE_FLAG_ROBUST
  unsigned threads = 0;            // 0: all hardware threads
};

// True when the bench was built with Embree.
bool embree_available();
// "3.13.5", or "" without Embree.
std::string embree_version();

// Builds the Embree scene (its build_ms in stats() covers device creation,
// buffer setup and rtcCommitScene). intersect_counting is not available and
// throws std::logic_error. Throws std::runtime_error with Embree's message
// when the device or the scene cannot be created, std::invalid_argument for a
// bad quality name, and std::logic_error without Embree.
std::unique_ptr<Accelerator> make_embree_tracer(const TriangleMesh& mesh, const EmbreeOptions& options);

}  // namespace rtaccel::bench
