// Concurrent tracing: several threads query one built structure at once, also
// while another thread builds a second structure. A structure is immutable
// after its build, so every thread must get exactly the answer of a
// single-threaded naive reference computed before any thread starts.
//
// These tests are the ones `make test-tsan` runs under ThreadSanitizer
// (scripts/test-tsan.sh). The core of the claim is checked on plain
// std::threads with no oneTBB in the tracing path: the inline single-ray
// queries, and the Accelerator interface with threads = 1 (which traces on
// the calling thread). The TBB-batched variant runs too; see tests/tsan.supp
// for what TSan is told about the uninstrumented libtbb.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/median_builder.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/grid/uniform_grid.hpp"
#include "rtaccel/naive/naive.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

constexpr int kTracingThreads = 4;
// naive tests every triangle per ray: it traces a prefix of the rays only.
constexpr std::size_t kNaiveRays = 384;

// A scene, its rays and the naive answer, computed once on one thread.
struct ReferenceScene {
  TriangleMesh mesh;
  std::vector<Ray> rays;
  std::vector<Hit> hits;
  std::vector<std::uint8_t> occluded;
};

ReferenceScene make_reference_scene(TriangleMesh mesh, std::uint64_t seed, unsigned side) {
  ReferenceScene scene;
  scene.mesh = std::move(mesh);
  auto ray_accel = test::build(scene.mesh, "bvh-sah", 1);
  gen::RayOptions options;
  options.width = side;
  options.height = side;
  options.seed = seed;
  // Diffuse rays start on the surface (hits and misses mixed); random rays
  // start anywhere in the box.
  for (gen::RayKind kind : {gen::RayKind::diffuse, gen::RayKind::random}) {
    const std::vector<Ray> rays = gen::generate_rays(kind, scene.mesh, *ray_accel, options);
    scene.rays.insert(scene.rays.end(), rays.begin(), rays.end());
  }
  const naive::TriangleList reference = naive::TriangleList::build(scene.mesh);
  for (const Ray& ray : scene.rays) {
    scene.hits.push_back(reference.intersect(ray));
    scene.occluded.push_back(reference.occluded(ray) ? 1 : 0);
  }
  return scene;
}

// The structure every tracing thread shares.
const ReferenceScene& traced_scene() {
  static const ReferenceScene scene = make_reference_scene(gen::clustered_triangles(4000, 21), 21, 48);
  return scene;
}
// The mesh a second structure is built over while the first one is traced.
const ReferenceScene& built_scene() {
  static const ReferenceScene scene = make_reference_scene(gen::uniform_triangles(3000, 22), 22, 16);
  return scene;
}

bool same_hit(const Hit& a, const Hit& b) { return a.prim == b.prim && a.t == b.t && a.u == b.u && a.v == b.v; }

// What one thread saw; checked on the main thread after join (gtest
// assertions stay on the main thread).
struct ThreadReport {
  std::size_t rays = 0;
  std::size_t wrong_hits = 0;
  std::size_t wrong_occluded = 0;
  std::string first_error;

  void check(const ReferenceScene& scene, std::size_t ray, const Hit& hit, std::uint8_t occluded,
             const std::string& label) {
    ++rays;
    if (!same_hit(hit, scene.hits[ray])) {
      if (wrong_hits++ == 0)
        first_error = label + " ray " + std::to_string(ray) + ": prim " + std::to_string(hit.prim) +
                      " vs reference " + std::to_string(scene.hits[ray].prim);
    }
    if (occluded != scene.occluded[ray]) {
      if (wrong_occluded++ == 0 && first_error.empty()) first_error = label + " ray " + std::to_string(ray) + ": occluded";
    }
  }
};

// Runs `body(thread_index, report)` on kTracingThreads std::threads at once
// (plus `extra` on one more thread, if given) and checks every report.
void run_threads(const std::function<void(int, ThreadReport&)>& body, const std::function<void()>& extra = {}) {
  std::vector<ThreadReport> reports(kTracingThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kTracingThreads; ++t)
    threads.emplace_back([&, t] {
      // Start together, so that the queries really overlap.
      ready.fetch_add(1);
      while (ready.load() < kTracingThreads) std::this_thread::yield();
      body(t, reports[t]);
    });
  std::thread extra_thread;
  if (extra) extra_thread = std::thread(extra);
  for (std::thread& thread : threads) thread.join();
  if (extra_thread.joinable()) extra_thread.join();
  for (int t = 0; t < kTracingThreads; ++t) {
    EXPECT_GT(reports[t].rays, 0u) << "thread " << t;
    EXPECT_EQ(reports[t].wrong_hits, 0u) << "thread " << t << ": " << reports[t].first_error;
    EXPECT_EQ(reports[t].wrong_occluded, 0u) << "thread " << t << ": " << reports[t].first_error;
  }
}

// Each thread starts at a different ray and wraps around, so the threads
// walk different parts of the structure at the same moment.
template <class Structure>
void trace_inline(const Structure& structure, const ReferenceScene& scene, std::size_t ray_count, int thread,
                  ThreadReport& report, const std::string& label) {
  const std::size_t start = ray_count * std::size_t(thread) / kTracingThreads;
  for (std::size_t k = 0; k < ray_count; ++k) {
    const std::size_t i = (start + k) % ray_count;
    const Hit hit = structure.template intersect<WatertightTest>(scene.rays[i]);
    const bool occluded = structure.template occluded<WatertightTest>(scene.rays[i]);
    report.check(scene, i, hit, occluded ? 1 : 0, label);
  }
}

TEST(ConcurrentTracing, InlineQueriesFromStdThreads) {
  const ReferenceScene& scene = traced_scene();
  BuildOptions options;
  options.threads = 1;
  const bvh::Bvh2 median = bvh::ObjectMedianBuilder(options).build(scene.mesh);
  const bvh::Bvh2 sah = bvh::BinnedSahBuilder(options).build(scene.mesh);
  const grid::UniformGrid uniform_grid = grid::build_uniform_grid(scene.mesh, options);
  const naive::TriangleList list = naive::TriangleList::build(scene.mesh);
  const std::size_t all = scene.rays.size();
  run_threads([&](int thread, ThreadReport& report) {
    trace_inline(median, scene, all, thread, report, "bvh-median");
    trace_inline(sah, scene, all, thread, report, "bvh-sah");
    trace_inline(uniform_grid, scene, all, thread, report, "grid");
    trace_inline(list, scene, kNaiveRays, thread, report, "naive");
  });
}

// Batch queries through the Accelerator interface: closest, any and counting.
void trace_batches(const Accelerator& accel, const ReferenceScene& scene, int thread, ThreadReport& report) {
  const std::string name = accel.stats().accel;
  const std::size_t count = name == "naive" ? kNaiveRays : scene.rays.size();
  // Batches of different sizes and offsets per thread; all but thread 0's
  // exceed detail::kRaysPerTask (256), so with threads > 1 they go to TBB.
  const std::size_t batch = 97 + 300 * std::size_t(thread);
  for (std::size_t begin = (count * std::size_t(thread)) / kTracingThreads % batch; begin < count; begin += batch) {
    const std::size_t size = std::min(batch, count - begin);
    const std::span<const Ray> rays(scene.rays.data() + begin, size);
    std::vector<Hit> hits(size), counted_hits(size);
    std::vector<std::uint8_t> occluded(size);
    std::vector<RayCost> costs(size);
    accel.intersect(rays, hits);
    accel.occluded(rays, occluded);
    accel.intersect_counting(rays, counted_hits, costs);
    for (std::size_t k = 0; k < size; ++k) {
      report.check(scene, begin + k, hits[k], occluded[k], name);
      report.check(scene, begin + k, counted_hits[k], occluded[k], name + " counting");
    }
  }
}

class ConcurrentAccelerator : public ::testing::TestWithParam<std::string> {};

TEST_P(ConcurrentAccelerator, OneThreadPerBatchFromStdThreads) {
  const ReferenceScene& scene = traced_scene();
  const auto accel = test::build(scene.mesh, GetParam(), 1);  // threads = 1: traced on the caller
  run_threads([&](int thread, ThreadReport& report) { trace_batches(*accel, scene, thread, report); });
}

TEST_P(ConcurrentAccelerator, TbbBatchesFromStdThreads) {
  const ReferenceScene& scene = traced_scene();
  const auto accel = test::build(scene.mesh, GetParam(), 2);  // every batch on its own 2-thread arena
  run_threads([&](int thread, ThreadReport& report) { trace_batches(*accel, scene, thread, report); });
}

// One thread builds every kind of structure over a second mesh (and checks
// it) while the others keep tracing the first, until the builder is done.
void trace_while_building(const std::string& name, unsigned threads) {
  const ReferenceScene& scene = traced_scene();
  const ReferenceScene& second = built_scene();
  const auto accel = test::build(scene.mesh, name, threads);
  std::atomic<bool> building{true};
  ThreadReport builder_report;
  std::size_t structures_built = 0;
  auto builder = [&] {
    for (const std::string& second_name : accelerator_names()) {
      const auto built = test::build(second.mesh, second_name, threads);
      ++structures_built;
      const std::size_t count = second_name == "naive" ? kNaiveRays : second.rays.size();
      const std::span<const Ray> rays(second.rays.data(), count);
      std::vector<Hit> hits(count);
      std::vector<std::uint8_t> occluded(count);
      built->intersect(rays, hits);
      built->occluded(rays, occluded);
      for (std::size_t i = 0; i < count; ++i) builder_report.check(second, i, hits[i], occluded[i], second_name);
    }
    building.store(false);
  };
  run_threads(
      [&](int thread, ThreadReport& report) {
        // At least one pass; at most a bounded number, whatever the builder does.
        for (int pass = 0; pass < 200; ++pass) {
          trace_batches(*accel, scene, thread, report);
          if (!building.load()) break;
        }
      },
      builder);
  EXPECT_EQ(structures_built, accelerator_names().size());
  EXPECT_GT(builder_report.rays, 0u);
  EXPECT_EQ(builder_report.wrong_hits + builder_report.wrong_occluded, 0u) << builder_report.first_error;
}

TEST_P(ConcurrentAccelerator, TraceOneThreadWhileAnotherBuilds) { trace_while_building(GetParam(), 1); }
TEST_P(ConcurrentAccelerator, TraceWithTbbWhileAnotherBuildsWithTbb) { trace_while_building(GetParam(), 2); }

INSTANTIATE_TEST_SUITE_P(EveryAccelerator, ConcurrentAccelerator, ::testing::ValuesIn(accelerator_names()),
                         test::accel_param_name);

}  // namespace
}  // namespace rtaccel
