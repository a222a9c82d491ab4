// Intel Embree 3 behind rtaccel's Accelerator interface, so the bench traces
// it exactly like its own structures: the same mesh (its valid triangles, hit
// indices mapped back to the mesh's order), the same rays, batches split over
// a oneTBB arena of the same number of threads with the same grain as
// rtaccel's batches (ray_split.hpp). Each task's rays go to Embree in one of
// its query forms (EmbreeQuery): one ray per call, packets of 8 or 16
// consecutive rays, or a stream of the task's rays.
//
// Compiled only when CMake finds Embree 3 (RTACCEL_HAVE_EMBREE); the header
// itself needs no Embree.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rtaccel/accelerator.hpp"

namespace rtaccel::bench {

// How a task's rays are handed to Embree.
enum class EmbreeQuery {
  single,             // rtcIntersect1 / rtcOccluded1 per ray
  packet8,            // rtcIntersect8 / rtcOccluded8 on 8 consecutive rays, a valid mask for the tail
  packet16,           // rtcIntersect16 / rtcOccluded16 likewise
  stream_coherent,    // rtcIntersect1M / rtcOccluded1M, RTC_INTERSECT_CONTEXT_FLAG_COHERENT
  stream_incoherent,  // the same with RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT
};

// Every form, in the order above.
const std::vector<EmbreeQuery>& all_embree_queries();
// "single", "packet8", "packet16", "stream-coherent", "stream-incoherent".
const char* to_string(EmbreeQuery query);
// The inverse of to_string; throws std::invalid_argument for anything else.
EmbreeQuery parse_embree_query(const std::string& name);

struct EmbreeOptions {
  // rtcNewDevice configuration, e.g. "" (Embree picks the best ISA it was
  // compiled for) or "isa=avx2". "threads=N" is added for threads != 0.
  std::string device_config;
  std::string quality = "medium";  // build quality: low, medium or high
  bool robust = false;             // RTC_SCENE_FLAG_ROBUST
  unsigned threads = 0;            // 0: all hardware threads
  EmbreeQuery query = EmbreeQuery::single;  // make_embree_tracer's query form
};

// True when the bench was built with Embree.
bool embree_available();
// "3.13.5", or "" without Embree.
std::string embree_version();

// One Embree scene over a mesh, built once and traced in any query form on
// any number of threads (the device's own threads=N only sizes its builds).
class EmbreeScene {
 public:
  virtual ~EmbreeScene() = default;
  // Whether the device runs `query` natively: single always; packets and
  // streams by RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED, ..._RAY16_...
  // and RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED. A form it lacks is refused.
  virtual bool supports(EmbreeQuery query) const = 0;
  // Closest hit / any hit of every ray, as Accelerator::intersect and
  // occluded; threads 0: all hardware threads. Throws
  // std::invalid_argument for a form the device lacks.
  virtual void intersect(EmbreeQuery query, unsigned threads, std::span<const Ray> rays,
                         std::span<Hit> hits) const = 0;
  virtual void occluded(EmbreeQuery query, unsigned threads, std::span<const Ray> rays,
                        std::span<std::uint8_t> occluded) const = 0;
  // accel "embree", the triangle counts and build_ms (device creation,
  // buffer setup and rtcCommitScene).
  virtual AccelStats stats() const = 0;
  // What the device holds by its memory monitor after the build: the
  // structure and Embree's copy of the vertex and index buffers.
  virtual std::size_t device_bytes() const = 0;
};

// Builds the scene: options.query is not used. Throws std::runtime_error
// with Embree's message when the device or the scene cannot be created,
// std::invalid_argument for a bad quality name, and std::logic_error without
// Embree.
std::shared_ptr<const EmbreeScene> make_embree_scene(const TriangleMesh& mesh, const EmbreeOptions& options);

// The scene as an Accelerator that traces with one query form on `threads`
// threads. intersect_counting is not available and throws std::logic_error.
// Throws std::invalid_argument when the scene's device lacks the form.
std::unique_ptr<Accelerator> embree_accelerator(std::shared_ptr<const EmbreeScene> scene, EmbreeQuery query,
                                                unsigned threads);

// make_embree_scene traced by embree_accelerator with options.query on
// options.threads threads.
std::unique_ptr<Accelerator> make_embree_tracer(const TriangleMesh& mesh, const EmbreeOptions& options);

}  // namespace rtaccel::bench
