// Concurrent tracing: several threads query one built structure at once, also
// while another thread builds a second structure. A structure is immutable
// after its build, so every thread must get exactly the answer of a
// single-threaded naive reference computed before any thread starts.
// Scenes (at the end): threads query one committed scene of instances, also
// while another thread edits and commits a second scene that instances the
// same scene; each must get exactly the scene's own single-threaded answers
// from before the threads started.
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
#include <bit>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "rtaccel/bvh/binned_sah_builder.hpp"
#include "rtaccel/bvh/median_builder.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/grid/uniform_grid.hpp"
#include "rtaccel/naive/naive.hpp"
#include "rtaccel/scene.hpp"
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

// ---------------------------------------------------------------------------
// Scenes. A committed scene is queried from several std::threads at once: a
// scene of instances of a shared scene B, while nothing commits, and while
// another thread keeps editing and committing a second scene that instances
// B too (and a scene of its own). The contract (scene.hpp) allows exactly
// this: the committing thread never commits a scene that a queried scene
// instances; it only reads B's committed state, as the queried scene's
// queries do. Every scene here uses threads = 1, so builds and batch queries
// run on the calling thread, where TSan sees every access.

// A rotation by `angle` about a unit axis, a uniform scale and a translation.
Transform3x4 placement(Vec3f axis, float angle, float scale, Vec3f offset) {
  axis = normalize(axis);
  const double c = std::cos(double(angle)), s = std::sin(double(angle)), k = 1.0 - c;
  const double x = axis.x, y = axis.y, z = axis.z;
  const double r[3][3] = {{c + x * x * k, x * y * k - z * s, x * z * k + y * s},
                          {y * x * k + z * s, c + y * y * k, y * z * k - x * s},
                          {z * x * k - y * s, z * y * k + x * s, c + z * z * k}};
  Transform3x4 t;
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) t.m[row * 4 + column] = static_cast<float>(r[row][column] * scale);
    t.m[row * 4 + 3] = offset[row];
  }
  return t;
}

// Unit spheres at x = 0, 3, 6: the callbacks run on the querying threads.
UserGeometry user_spheres() {
  UserGeometry spheres;
  spheres.primitive_count = 3;
  spheres.bounds = [](std::uint32_t i) {
    const float x = 3.0f * static_cast<float>(i);
    return Aabb{{x - 1, -1, -1}, {x + 1, 1, 1}};
  };
  spheres.intersect = [](const Ray& ray, std::uint32_t i, Hit& hit) {
    const Vec3f oc = ray.org - Vec3f{3.0f * static_cast<float>(i), 0, 0};
    const float a = dot(ray.dir, ray.dir), b = dot(oc, ray.dir), c = dot(oc, oc) - 1.0f;
    const float disc = b * b - a * c;
    if (disc < 0) return false;
    for (const float t : {(-b - std::sqrt(disc)) / a, (-b + std::sqrt(disc)) / a}) {
      if (t >= ray.tmin && t <= ray.tmax) {
        hit.t = t;
        return true;
      }
    }
    return false;
  };
  return spheres;
}

SceneOptions one_thread_scene() {
  SceneOptions options;
  options.build.threads = 1;
  return options;
}

// The shared scene B: a closed sphere, a cube and user spheres.
std::shared_ptr<Scene> make_shared_scene(const SceneOptions& options) {
  auto scene = std::make_shared<Scene>(options);
  scene->add_mesh(gen::displaced_sphere(10));
  TriangleMesh cube = test::make_cube(-0.4f, 0.4f);
  for (Vec3f& p : cube.positions) p += Vec3f{0.0f, 1.5f, 0.0f};
  scene->add_mesh(std::move(cube));
  scene->add_user_geometry(user_spheres());
  scene->commit();
  return scene;
}

// `count` instances of `child` on a ring, turned, scaled and tilted, masks
// cycling through 1, 2 and all bits.
void add_ring_of_instances(Scene& scene, const std::shared_ptr<const Scene>& child, int count, float radius,
                           std::uint32_t first_id) {
  for (int i = 0; i < count; ++i) {
    const float angle = 6.2831853f * static_cast<float>(i) / static_cast<float>(count);
    const Vec3f offset{radius * std::cos(angle), 0.7f * static_cast<float>(i % 3) - 0.7f, radius * std::sin(angle)};
    const std::uint32_t mask = i % 3 == 0 ? 0x1u : i % 3 == 1 ? 0x2u : 0xFFFFFFFFu;
    scene.add_instance(child, placement({0.3f, 1.0f, 0.2f * static_cast<float>(i)}, 0.4f * static_cast<float>(i),
                                        0.6f + 0.05f * static_cast<float>(i % 5), offset),
                       mask, first_id + static_cast<std::uint32_t>(i));
  }
}

// Rays into a box from outside (toward random points of it) and from random
// points inside (random directions), with masks cycling through all bits, 1
// and 2; and the scene's own single-threaded answers.
struct SceneQueries {
  std::vector<Ray> rays;
  std::vector<std::uint32_t> masks;
  std::vector<Hit> hits;
  std::vector<std::uint8_t> occluded;
};

SceneQueries scene_queries(const Scene& scene, std::size_t count, std::uint32_t seed) {
  SceneQueries queries;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const Aabb box = scene.bounds();
  const Vec3f center = box.center(), half = box.extent() * 0.5f;
  const float radius = length(box.extent());
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3f inside = center + Vec3f{unit(rng) * half.x, unit(rng) * half.y, unit(rng) * half.z};
    const Vec3f random_dir{unit(rng), unit(rng), unit(rng)};
    Ray ray;
    if (i % 2 == 0) {
      ray.org = center + normalize(random_dir) * radius;
      ray.dir = inside - ray.org;
    } else {
      ray.org = inside;
      ray.dir = random_dir;
    }
    queries.rays.push_back(ray);
    queries.masks.push_back(i % 3 == 0 ? 0xFFFFFFFFu : i % 3 == 1 ? 0x1u : 0x2u);
    queries.hits.push_back(scene.intersect(ray, queries.masks.back()));
    queries.occluded.push_back(scene.occluded(ray, queries.masks.back()) ? 1 : 0);
  }
  return queries;
}

bool same_scene_hit(const Hit& a, const Hit& b) {
  return std::bit_cast<std::uint32_t>(a.t) == std::bit_cast<std::uint32_t>(b.t) && a.prim == b.prim &&
         std::bit_cast<std::uint32_t>(a.u) == std::bit_cast<std::uint32_t>(b.u) &&
         std::bit_cast<std::uint32_t>(a.v) == std::bit_cast<std::uint32_t>(b.v) && a.geom == b.geom &&
         a.inst == b.inst;
}

std::string describe_hit(const Hit& hit) {
  return "inst " + std::to_string(hit.inst) + " geom " + std::to_string(hit.geom) + " prim " +
         std::to_string(hit.prim) + " t " + std::to_string(hit.t);
}

// What one querying thread saw, checked on the main thread after join.
struct SceneReport {
  std::size_t rays = 0, wrong = 0;
  std::string first_error;

  void check(const SceneQueries& queries, std::size_t ray, const Hit& hit, std::uint8_t occluded,
             const std::string& label) {
    ++rays;
    if (same_scene_hit(hit, queries.hits[ray]) && occluded == queries.occluded[ray]) return;
    if (wrong++ == 0)
      first_error = label + " ray " + std::to_string(ray) + ": " + describe_hit(hit) + ", occluded " +
                    std::to_string(occluded) + "; before the threads: " + describe_hit(queries.hits[ray]) +
                    ", occluded " + std::to_string(queries.occluded[ray]);
  }
};

// One pass over the queries from a thread's own starting point: single-ray
// queries, then batches (on the calling thread where the scene has
// threads = 1, on oneTBB workers otherwise).
void query_scene(const Scene& scene, const SceneQueries& queries, int thread, SceneReport& report,
                 const std::string& label) {
  const std::size_t count = queries.rays.size();
  const std::size_t start = count * std::size_t(thread) / kTracingThreads;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = (start + k) % count;
    report.check(queries, i, scene.intersect(queries.rays[i], queries.masks[i]),
                 scene.occluded(queries.rays[i], queries.masks[i]) ? 1 : 0, label + " single");
  }
  const std::size_t batch = 61 + 40 * std::size_t(thread);
  for (std::size_t begin = start % batch; begin < count; begin += batch) {
    const std::size_t size = std::min(batch, count - begin);
    const std::span<const Ray> rays(queries.rays.data() + begin, size);
    const std::span<const std::uint32_t> masks(queries.masks.data() + begin, size);
    std::vector<Hit> hits(size);
    std::vector<std::uint8_t> occluded(size, 2);
    scene.intersect(rays, hits, masks);
    scene.occluded(rays, occluded, masks);
    for (std::size_t k = 0; k < size; ++k) report.check(queries, begin + k, hits[k], occluded[k], label + " batch");
  }
}

void run_scene_threads(const std::function<void(int, SceneReport&)>& body, const std::function<void()>& extra = {}) {
  std::vector<SceneReport> reports(kTracingThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kTracingThreads; ++t)
    threads.emplace_back([&, t] {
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
    EXPECT_EQ(reports[t].wrong, 0u) << "thread " << t << ": " << reports[t].first_error;
  }
}

// The answers are worth checking: hits through instances (of the meshes and
// of the user spheres) and misses both occur.
void expect_mixed_answers(const SceneQueries& queries, bool through_instances) {
  std::size_t hits = 0, instanced = 0, user = 0;
  for (const Hit& hit : queries.hits) {
    hits += hit.is_hit();
    instanced += hit.is_hit() && hit.inst != kInvalidId;
    user += hit.is_hit() && hit.geom == 2;
  }
  EXPECT_GT(hits, queries.hits.size() / 16);
  EXPECT_LT(hits, queries.hits.size());
  if (through_instances) {
    EXPECT_GT(instanced, queries.hits.size() / 10);
  }
  EXPECT_GT(user, 0u);
}

void query_instances_while_nothing_commits(unsigned threads) {
  SceneOptions options = one_thread_scene();
  options.build.threads = threads;
  const std::shared_ptr<Scene> shared = make_shared_scene(options);
  Scene world(options);
  add_ring_of_instances(world, shared, 24, 8.0f, 100);
  world.commit();
  const SceneQueries world_queries = scene_queries(world, 600, 31);
  const SceneQueries shared_queries = scene_queries(*shared, 300, 32);
  expect_mixed_answers(world_queries, true);
  expect_mixed_answers(shared_queries, false);
  run_scene_threads([&](int thread, SceneReport& report) {
    // The instancing scene and the instanced one, queried directly, at once.
    for (int pass = 0; pass < 2; ++pass) {
      query_scene(world, world_queries, thread, report, "world");
      query_scene(*shared, shared_queries, thread, report, "instanced scene");
    }
  });
}

TEST(ConcurrentScene, QueriesThroughInstancesFromStdThreads) { query_instances_while_nothing_commits(1); }
TEST(ConcurrentScene, TbbBatchesThroughInstancesFromStdThreads) { query_instances_while_nothing_commits(2); }

// The editing thread's scenes: D (two views of the thread's own arrays, a
// sphere and a cube, moving: refitted in place) and C (an owned moving mesh,
// rebuilt, instances of D and of the shared scene B whose transforms change,
// toggled instances, and commits that must fail); C rebuilds every
// frame, so that both update paths run beside the queries. Each frame's answers on C's probe rays are
// recorded, so that a replay with no other thread running can check them.
SceneOptions always_rebuild_scene() {
  SceneOptions options = one_thread_scene();
  options.rebuild.mode = RebuildPolicy::Mode::always_rebuild;
  return options;
}

struct EditedScenes {
  std::shared_ptr<Scene> child;
  Scene scene;
  TriangleMesh sphere_rest = gen::displaced_sphere(5);
  TriangleMesh own_rest = gen::clustered_triangles(400, 9);
  // The child's views: the sphere, 3 floats per vertex; the cube, 4.
  std::vector<float> sphere_vertices, cube_vertices;
  std::vector<std::uint32_t> sphere_indices, cube_indices;
  GeometryId child_sphere = 0, child_cube = 0, own_mesh = 0;
  std::vector<GeometryId> instances;
  std::vector<Ray> probes;
  std::size_t failed_commits = 0;

  explicit EditedScenes(const std::shared_ptr<const Scene>& shared)
      : child(std::make_shared<Scene>(one_thread_scene())), scene(always_rebuild_scene()) {
    for (const Vec3f& p : sphere_rest.positions) sphere_vertices.insert(sphere_vertices.end(), {p.x, p.y, p.z});
    for (const auto& tri : sphere_rest.indices) sphere_indices.insert(sphere_indices.end(), tri.begin(), tri.end());
    const TriangleMesh cube = test::make_cube(-0.5f, 0.5f);
    for (const Vec3f& p : cube.positions) cube_vertices.insert(cube_vertices.end(), {p.x + 2.0f, p.y, p.z, 0.0f});
    for (const auto& tri : cube.indices) cube_indices.insert(cube_indices.end(), tri.begin(), tri.end());
    MeshView sphere_view;
    sphere_view.vertices = sphere_vertices.data();
    sphere_view.vertex_count = sphere_rest.positions.size();
    sphere_view.indices = sphere_indices.data();
    sphere_view.triangle_count = sphere_rest.indices.size();
    MeshView cube_view;
    cube_view.vertices = cube_vertices.data();
    cube_view.vertex_count = cube.positions.size();
    cube_view.vertex_stride = 4 * sizeof(float);
    cube_view.indices = cube_indices.data();
    cube_view.triangle_count = cube.indices.size();
    child_sphere = child->add_mesh(sphere_view);
    child_cube = child->add_mesh(cube_view);
    child->commit();
    own_mesh = scene.add_mesh(own_rest);
    for (int i = 0; i < 3; ++i) instances.push_back(scene.add_instance(child, frame_transform(i, 0), 0xFFFFFFFFu, 10u + i));
    for (int i = 3; i < 5; ++i) instances.push_back(scene.add_instance(shared, frame_transform(i, 0), 0xFFFFFFFFu, 10u + i));
    scene.commit();
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    for (int i = 0; i < 96; ++i) {
      const Vec3f from = normalize(Vec3f{unit(rng), unit(rng), unit(rng)}) * 20.0f;
      const Vec3f to{6.0f * unit(rng), 2.0f * unit(rng), 6.0f * unit(rng)};
      probes.push_back(test::make_ray(from, to - from));
    }
  }

  static Transform3x4 frame_transform(int instance, int frame) {
    const float angle = 0.5f * static_cast<float>(instance) + 0.2f * static_cast<float>(frame);
    return placement({1.0f, 0.5f, 0.25f * static_cast<float>(instance)}, angle, 0.8f + 0.1f * static_cast<float>(instance),
                     {4.0f * std::cos(angle), 0.3f * static_cast<float>(frame % 4), 4.0f * std::sin(angle)});
  }

  std::vector<Hit> probe() const {
    std::vector<Hit> hits(probes.size());
    scene.intersect(probes, hits);
    return hits;
  }

  // Frame `frame`'s edits and commits; returns C's answers on the probes.
  std::vector<Hit> run_frame(int frame, std::string& error) {
    const float phase = 0.4f * static_cast<float>(frame);
    for (std::size_t v = 0; v < sphere_rest.positions.size(); ++v) {
      const Vec3f p = sphere_rest.positions[v] * (1.0f + 0.2f * std::sin(3.0f * sphere_rest.positions[v].x + phase));
      sphere_vertices[3 * v] = p.x, sphere_vertices[3 * v + 1] = p.y, sphere_vertices[3 * v + 2] = p.z;
    }
    child->vertices_changed(child_sphere);
    for (std::size_t v = 0; v < cube_vertices.size(); v += 4) cube_vertices[v + 1] += 0.05f * std::sin(phase);
    child->vertices_changed(child_cube);
    child->commit();  // before the scene above it

    std::vector<Vec3f> moved = own_rest.positions;
    for (Vec3f& p : moved) p += Vec3f{0.1f * std::cos(phase), 0.0f, 0.1f * std::sin(phase)};
    scene.update_vertices(own_mesh, moved);
    for (int i = 0; i < static_cast<int>(instances.size()); ++i) scene.set_transform(instances[i], frame_transform(i, frame));
    if (frame % 3 == 1) scene.disable(instances[frame % instances.size()]);
    if (frame % 3 == 2) scene.enable(instances[(frame - 1) % instances.size()]);
    if (frame % 4 == 3) {
      // An instance of a scene that was never committed: the commit fails and
      // the last commit still answers.
      const std::vector<Hit> before = probe();
      const GeometryId bad = scene.add_instance(std::make_shared<Scene>(one_thread_scene()), Transform3x4::identity());
      try {
        scene.commit();
        error = "frame " + std::to_string(frame) + ": commit with an uncommitted instanced scene succeeded";
      } catch (const SceneError&) {
        ++failed_commits;
      }
      const std::vector<Hit> after = probe();
      for (std::size_t r = 0; r < before.size() && error.empty(); ++r)
        if (!same_scene_hit(before[r], after[r]))
          error = "frame " + std::to_string(frame) + ": a failed commit changed probe " + std::to_string(r);
      scene.remove(bad);
    }
    scene.commit();
    return probe();
  }
};

constexpr int kEditedFrames = 16;

TEST(ConcurrentScene, QueriesWhileAnotherSceneCommitsFromStdThreads) {
  const std::shared_ptr<Scene> shared = make_shared_scene(one_thread_scene());
  Scene world(one_thread_scene());
  add_ring_of_instances(world, shared, 12, 7.0f, 100);
  world.add_mesh(gen::uniform_triangles(800, 41));
  world.commit();
  const SceneQueries queries = scene_queries(world, 500, 33);
  expect_mixed_answers(queries, true);

  EditedScenes edited(shared);
  std::vector<std::vector<Hit>> recorded;
  std::string editor_error;
  std::atomic<bool> editing{true};
  run_scene_threads(
      [&](int thread, SceneReport& report) {
        for (int pass = 0; pass < 200; ++pass) {
          query_scene(world, queries, thread, report, "world");
          if (!editing.load()) break;
        }
      },
      [&] {
        for (int frame = 1; frame <= kEditedFrames && editor_error.empty(); ++frame)
          recorded.push_back(edited.run_frame(frame, editor_error));
        editing.store(false);
      });
  EXPECT_EQ(editor_error, "");
  EXPECT_EQ(edited.failed_commits, std::size_t(kEditedFrames / 4));
  EXPECT_GT(edited.child->stats().refits, 0u);

  // The same frames again, on fresh scenes, with no other thread running.
  EditedScenes replay(shared);
  ASSERT_EQ(recorded.size(), std::size_t(kEditedFrames));
  std::size_t probe_hits = 0;
  for (int frame = 1; frame <= kEditedFrames; ++frame) {
    std::string replay_error;
    const std::vector<Hit> hits = replay.run_frame(frame, replay_error);
    EXPECT_EQ(replay_error, "");
    for (std::size_t r = 0; r < hits.size(); ++r) {
      probe_hits += hits[r].is_hit();
      EXPECT_TRUE(same_scene_hit(hits[r], recorded[frame - 1][r]))
          << "frame " << frame << " probe " << r << ": concurrent " << describe_hit(recorded[frame - 1][r])
          << ", replay " << describe_hit(hits[r]);
    }
  }
  EXPECT_GT(probe_hits, std::size_t(kEditedFrames) * replay.probes.size() / 8);
}

}  // namespace
}  // namespace rtaccel
