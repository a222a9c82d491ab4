// fuzz_build_trace: every registered accelerator, built over a fuzzed mesh
// with fuzzed build options (fuzz_scene.hpp), must give exactly the naive
// reference's answers on fuzzed rays: the same closest hit bit for bit
// (ties go to the lowest triangle index, so every structure returns
// naive's exact answer), the same occlusion, and the same hits again from
// the counting traversal. A disagreement prints the case and aborts.
//
// The reference itself is checked against what holds of any answer: a hit
// lies within [tmin, tmax] on a triangle that can be hit (indices in range,
// finite corners, non-zero area, judged here), with barycentric weights in
// [0, 1], and a ray is occluded exactly when it has a closest hit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_scene.hpp"
#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/wide_bvh.hpp"
#include "rtaccel/naive/naive.hpp"

namespace {

using namespace rtaccel;

bool same_bits(const Hit& a, const Hit& b) {
  return std::bit_cast<std::uint32_t>(a.t) == std::bit_cast<std::uint32_t>(b.t) && a.prim == b.prim &&
         std::bit_cast<std::uint32_t>(a.u) == std::bit_cast<std::uint32_t>(b.u) &&
         std::bit_cast<std::uint32_t>(a.v) == std::bit_cast<std::uint32_t>(b.v);
}

bool can_be_hit(const TriangleMesh& mesh, std::uint32_t prim) {
  if (prim >= mesh.indices.size()) return false;
  for (std::uint32_t index : mesh.indices[prim])
    if (index >= mesh.positions.size()) return false;
  const Vec3f a = mesh.positions[mesh.indices[prim][0]];
  const Vec3f b = mesh.positions[mesh.indices[prim][1]];
  const Vec3f c = mesh.positions[mesh.indices[prim][2]];
  const Vec3f n = cross(b - a, c - a);
  return is_finite(a) && is_finite(b) && is_finite(c) && is_finite(n) && !(n.x == 0 && n.y == 0 && n.z == 0);
}

// A barycentric weight: in [0, 1], up to the rounding of one division.
bool plausible_weight(float w) { return w >= 0.0f && w <= 1.0f + 1e-6f; }

void print_options(const BuildOptions& o) {
  std::fprintf(stderr, "options: triangle_test %s, grid_max_cells %zu, grid_lambda %g, sah_bins %u, max_leaf_size %u, "
               "sah_max_leaf_size %u, max_depth %u\n", to_string(o.triangle_test), o.grid_max_cells,
               static_cast<double>(o.grid_lambda), o.sah_bins, o.max_leaf_size, o.sah_max_leaf_size, o.max_depth);
}

void print_hit(const char* label, const Hit& h) {
  std::fprintf(stderr, "  %s: prim %u t %a u %a v %a\n", label, h.prim, static_cast<double>(h.t),
               static_cast<double>(h.u), static_cast<double>(h.v));
}

[[noreturn]] void disagreement(const fuzz::FuzzScene& scene, const std::string& accel, std::size_t ray_index,
                               const std::string& what, const Hit* expected = nullptr, const Hit* got = nullptr) {
  const Ray& r = scene.rays[ray_index];
  std::fprintf(stderr, "fuzz_build_trace: %s: %s on ray %zu of %zu (%zu triangles, %zu vertices)\n", accel.c_str(),
               what.c_str(), ray_index, scene.rays.size(), scene.mesh.indices.size(), scene.mesh.positions.size());
  print_options(scene.options);
  std::fprintf(stderr, "  ray: org %a %a %a dir %a %a %a tmin %a tmax %a\n", static_cast<double>(r.org.x),
               static_cast<double>(r.org.y), static_cast<double>(r.org.z), static_cast<double>(r.dir.x),
               static_cast<double>(r.dir.y), static_cast<double>(r.dir.z), static_cast<double>(r.tmin),
               static_cast<double>(r.tmax));
  if (expected != nullptr) print_hit("naive", *expected);
  if (got != nullptr) print_hit(accel.c_str(), *got);
  std::abort();
}

template <class Test>
void reference_answers(const fuzz::FuzzScene& scene, std::vector<Hit>& hits, std::vector<std::uint8_t>& occluded) {
  const naive::TriangleList list = naive::TriangleList::build(scene.mesh);
  for (std::size_t i = 0; i < scene.rays.size(); ++i) {
    const Ray& ray = scene.rays[i];
    hits[i] = list.intersect<Test>(ray);
    occluded[i] = list.occluded<Test>(ray) ? 1 : 0;
    if (hits[i].is_hit() != (occluded[i] == 1))
      disagreement(scene, "naive", i, occluded[i] ? "occluded but no closest hit" : "a closest hit but not occluded",
                   &hits[i]);
    if (hits[i].is_hit()) {
      if (!can_be_hit(scene.mesh, hits[i].prim)) disagreement(scene, "naive", i, "hit an invalid triangle", &hits[i]);
      if (!(hits[i].t >= ray.tmin && hits[i].t <= ray.tmax))
        disagreement(scene, "naive", i, "hit outside [tmin, tmax]", &hits[i]);
      if (!plausible_weight(hits[i].u) || !plausible_weight(hits[i].v))
        disagreement(scene, "naive", i, "barycentric weights outside [0, 1]", &hits[i]);
    } else if (!same_bits(hits[i], Hit{})) {
      disagreement(scene, "naive", i, "a miss that is not the miss record", &hits[i]);
    }
  }
}

// RTACCEL_FUZZ_SHOW=1: what an input decodes to, to judge seeds.
void show_scene(const fuzz::FuzzScene& scene, std::size_t valid, const std::vector<Hit>& hits) {
  std::size_t hit_count = 0;
  for (const Hit& h : hits) hit_count += h.is_hit();
  std::fprintf(stderr, "scene: %zu triangles (%zu valid), %zu vertices, %zu rays, %zu hit\n", scene.mesh.indices.size(),
               valid, scene.mesh.positions.size(), scene.rays.size(), hit_count);
  print_options(scene.options);
  for (std::size_t i = 0; i < hits.size(); ++i) print_hit(("ray " + std::to_string(i)).c_str(), hits[i]);
}

// True when float arithmetic can resolve the scene from this ray's origin:
// its coordinates' rounding (about 2^-24 of their size) is at most 2^-12 of
// the scene's extent. From farther away (an origin at 1e16 and a scene of
// 1e-21) every vertex minus the origin rounds to the same value, the
// triangle test's hits are rounding noise, and each structure's noise
// differs. Such rays still run (crashes, UB, hits inside [tmin, tmax]) but
// are not held to naive's exact answer. docs/fuzzing.md states this limit.
bool origin_resolves_scene(const Ray& ray, const Aabb& scene_bounds) {
  const float extent = max_abs_component(scene_bounds.max - scene_bounds.min);
  return max_abs_component(ray.org) * 0x1p-24f <= extent * 0x1p-12f;
}

// The same test for the one triangle a hit names: a scene made large by one
// long sliver can still hold a triangle of 1e-21 whose "hit" from 1.75e16
// away is rounding noise (found by CI's fuzz run: Moller-Trumbore in naive
// reported it, bvh-median's exact box test rightly missed its box).
bool origin_resolves_triangle(const Ray& ray, const TriangleMesh& mesh, std::uint32_t prim) {
  if (prim >= mesh.triangle_count()) return true;  // a miss
  const TriangleVertices triangle = mesh.vertices(prim);
  Aabb bounds;
  for (Vec3f vertex : {triangle.v0, triangle.v1, triangle.v2}) bounds.extend(vertex);
  return origin_resolves_scene(ray, bounds);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FuzzScene scene = fuzz::decode_scene({data, size});
  const std::size_t n = scene.rays.size();
  std::vector<Hit> expected(n);
  std::vector<std::uint8_t> expected_occluded(n);
  if (scene.options.triangle_test == TriangleTest::watertight)
    reference_answers<WatertightTest>(scene, expected, expected_occluded);
  else
    reference_answers<MollerTrumboreTest>(scene, expected, expected_occluded);
  const std::size_t valid = scene.mesh.validate().valid;
  const Aabb scene_bounds = scene.mesh.bounds();  // of the valid triangles
  if (std::getenv("RTACCEL_FUZZ_SHOW") != nullptr) show_scene(scene, valid, expected);

  // Every accelerator with its default kernel, and the wide BVHs' other
  // kernels too (the default is the widest the CPU has).
  std::vector<std::pair<std::string, std::string>> structures;
  for (const std::string& name : accelerator_names()) structures.emplace_back(name, "auto");
  for (const char* wide : {"bvh4", "bvh8"}) {
    structures.emplace_back(wide, "portable");
    if (bvh::cpu_has_avx512()) structures.emplace_back(wide, "avx2");
  }

  // The scene's rays again, repeated into a batch large enough to be traced
  // in traversal order (src/bvh/ordered_batch.hpp): every copy must get its
  // ray's answer.
  constexpr std::size_t kRepeatedBatch = 160;
  std::vector<Ray> repeated;
  if (n > 0)
    for (std::size_t i = 0; repeated.size() < kRepeatedBatch; ++i) repeated.push_back(scene.rays[i % n]);
  for (const auto& [name, wide_isa] : structures) {
    scene.options.accel = name;
    scene.options.wide_isa = wide_isa;
    const std::string label = wide_isa == "auto" ? name : name + " (" + wide_isa + " kernel)";
    const auto accel = make_accelerator(scene.mesh, scene.options);
    if (accel->stats().valid_triangles != valid)
      disagreement(scene, label, 0, "holds " + std::to_string(accel->stats().valid_triangles) + " triangles, not " +
                                       std::to_string(valid));
    std::vector<Hit> hits(n), counted(n);
    std::vector<std::uint8_t> occluded(n, 2);
    std::vector<RayCost> costs(n);
    accel->intersect(scene.rays, hits);
    accel->occluded(scene.rays, occluded);
    accel->intersect_counting(scene.rays, counted, costs);
    for (std::size_t i = 0; i < n; ++i) {
      if (!origin_resolves_scene(scene.rays[i], scene_bounds) ||
          !origin_resolves_triangle(scene.rays[i], scene.mesh, expected[i].prim) ||
          !origin_resolves_triangle(scene.rays[i], scene.mesh, hits[i].prim)) {
        const Ray& ray = scene.rays[i];
        if (hits[i].is_hit() && !(can_be_hit(scene.mesh, hits[i].prim) && hits[i].t >= ray.tmin && hits[i].t <= ray.tmax))
          disagreement(scene, label, i, "a hit outside [tmin, tmax] or on an invalid triangle", &expected[i], &hits[i]);
        continue;
      }
      if (!same_bits(hits[i], expected[i])) disagreement(scene, label, i, "closest hit differs", &expected[i], &hits[i]);
      if (!same_bits(counted[i], expected[i]))
        disagreement(scene, label, i, "closest hit (counting traversal) differs", &expected[i], &counted[i]);
      if (occluded[i] != expected_occluded[i])
        disagreement(scene, label, i, "occluded " + std::to_string(occluded[i]) + ", naive says " +
                                         std::to_string(expected_occluded[i]), &expected[i]);
    }
    std::vector<Hit> repeated_hits(repeated.size());
    std::vector<std::uint8_t> repeated_occluded(repeated.size(), 2);
    accel->intersect(repeated, repeated_hits);
    accel->occluded(repeated, repeated_occluded);
    for (std::size_t copy = 0; copy < repeated.size(); ++copy) {
      const std::size_t i = copy % n;
      if (!same_bits(repeated_hits[copy], hits[i]))
        disagreement(scene, label, i, "closest hit in a large batch differs", &hits[i], &repeated_hits[copy]);
      if (repeated_occluded[copy] != occluded[i])
        disagreement(scene, label, i, "occluded in a large batch differs", &expected[i]);
    }
  }
  return 0;
}
