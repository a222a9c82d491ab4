// Degenerate input: zero-area triangles, repeated vertices, NaN and infinite
// coordinates, flat scenes, identical triangles, a million triangles at one
// point. Every structure must build in bounded time and memory and answer
// exactly as the naive structure does over only the valid triangles.
//
// The reference is independent of the mesh validation under test: each case
// lists by construction which of its triangles are valid, and the reference
// is the naive structure over a mesh holding those triangles alone, its hit
// indices mapped back (the map keeps order, so ties still go to the lowest
// index).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

#ifdef RTACCEL_TEST_UNDER_SANITIZER
constexpr std::size_t kPileScale = 5;  // smaller piles at -O1 with ASan; never the million cases
#else
constexpr std::size_t kPileScale = 1;
#endif

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct DegenerateCase {
  TriangleMesh mesh;
  std::vector<std::uint32_t> valid;  // indices of the triangles that can be hit, ascending
  std::vector<Ray> rays;
};

std::uint32_t add_vertex(TriangleMesh& mesh, Vec3f p) {
  mesh.positions.push_back(p);
  return static_cast<std::uint32_t>(mesh.positions.size() - 1);
}
void add_triangle(DegenerateCase& scene, std::array<std::uint32_t, 3> tri, bool valid) {
  if (valid) scene.valid.push_back(static_cast<std::uint32_t>(scene.mesh.indices.size()));
  scene.mesh.indices.push_back(tri);
}
void add_triangle(DegenerateCase& scene, Vec3f a, Vec3f b, Vec3f c, bool valid) {
  add_triangle(scene, {add_vertex(scene.mesh, a), add_vertex(scene.mesh, b), add_vertex(scene.mesh, c)}, valid);
}

// Rays from a shell around `target` (radius `distance`) toward random points
// of the box, a quarter of them along an axis; some with a short tmax or a
// tmin past the target.
std::vector<Ray> rays_toward(const Aabb& target, float distance, std::size_t count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3f e = target.extent();
    const Vec3f aim = target.min + Vec3f(e.x * unit(rng), e.y * unit(rng), e.z * unit(rng));
    Vec3f offset;
    if (i % 4 == 3) {
      const int axis = int(i / 4) % 3;
      offset[axis] = (i / 12) % 2 ? distance : -distance;
    } else {
      offset = normalize(Vec3f(gauss(rng), gauss(rng), gauss(rng))) * distance;
    }
    Ray ray = test::make_ray(aim + offset, -offset);
    if (i % 16 == 5) ray.tmax = 0.5f;  // stops halfway: mostly misses
    if (i % 16 == 9) ray.tmin = 1.5f;  // starts past the aim point
    rays.push_back(ray);
  }
  return rays;
}

// Bounds a structure's memory by its triangle count: a BVH2 has at most
// 2n - 1 nodes; the grid at most grid_max_cells cells and the reference
// budget the grid builder documents (32 per triangle, at least 2^24).
void expect_bounded(const AccelStats& stats, const BuildOptions& options, std::size_t valid) {
  EXPECT_EQ(stats.valid_triangles, valid);
  const std::size_t triangle_data = valid * (sizeof(TriangleVertices) + sizeof(std::uint32_t));
  if (stats.accel == "grid") {
    const std::size_t references = std::max<std::size_t>(32 * valid, std::size_t{1} << 24);
    EXPECT_LE(stats.nodes, options.grid_max_cells);
    EXPECT_LE(stats.total_bytes(), triangle_data + 4 * (options.grid_max_cells + 1) + 4 * references);
  } else if (stats.accel != "naive") {
    EXPECT_LE(stats.nodes, valid == 0 ? 0 : 2 * valid - 1);
    EXPECT_LE(stats.max_depth, options.max_depth);
    // No leaf beyond the builder's leaf size (the depth limit is far away).
    const std::size_t leaf_limit = stats.accel == "bvh-median" ? options.max_leaf_size : options.sah_max_leaf_size;
    EXPECT_LE(stats.max_leaf_triangles, leaf_limit);
    // Beyond a compact structure's copy of the mesh, which is the mesh's
    // size (compact_bvh_test checks it), not the valid triangles'.
    EXPECT_LE(stats.total_bytes() - stats.mesh_copy_bytes, triangle_data + 2 * valid * sizeof(bvh::Bvh2Node));
  } else {
    EXPECT_LE(stats.total_bytes(), triangle_data);
  }
}

// Builds every structure over the case and checks it against the reference.
// Returns nothing; prints one line of figures per structure.
void check_case(const std::string& label, const DegenerateCase& scene) {
  // The case's own idea of validity must be the mesh's.
  const MeshValidation validation = scene.mesh.validate();
  ASSERT_EQ(validation.valid, scene.valid.size()) << label;
  for (std::uint32_t id : scene.valid) ASSERT_EQ(validation.flags[id], TriangleFlag::valid) << label << " " << id;

  TriangleMesh valid_only;
  valid_only.positions = scene.mesh.positions;
  for (std::uint32_t id : scene.valid) valid_only.indices.push_back(scene.mesh.indices[id]);
  const naive::TriangleList reference = naive::TriangleList::build(valid_only);
  ASSERT_EQ(reference.triangles.size(), scene.valid.size());
  std::vector<Hit> expected(scene.rays.size());
  std::vector<std::uint8_t> expected_occluded(scene.rays.size());
  std::size_t reference_hits = 0;
  for (std::size_t i = 0; i < scene.rays.size(); ++i) {
    expected[i] = reference.intersect(scene.rays[i]);
    if (expected[i].is_hit()) expected[i].prim = scene.valid[expected[i].prim];
    expected_occluded[i] = reference.occluded(scene.rays[i]) ? 1 : 0;
    reference_hits += expected[i].is_hit();
  }
  // A case whose rays never hit would check nothing (except the empty ones).
  if (!scene.valid.empty()) {
    EXPECT_GT(reference_hits, scene.rays.size() / 10) << label;
  }

  for (const std::string& name : accelerator_names()) {
    BuildOptions options;
    options.accel = name;
    const auto start = std::chrono::steady_clock::now();
    const auto accel = make_accelerator(scene.mesh, options);
    const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const AccelStats stats = accel->stats();
    std::printf("[ figures  ] %-28s %-10s triangles %8zu valid %8zu build %9.1f ms  bytes %10zu  nodes %8zu depth %2u "
                "max leaf %zu\n",
                label.c_str(), name.c_str(), scene.mesh.triangle_count(), scene.valid.size(), wall_ms,
                stats.total_bytes(), stats.nodes, stats.max_depth, stats.max_leaf_triangles);
    expect_bounded(stats, options, scene.valid.size());

    // naive tests every triangle per ray: a prefix of the rays for it.
    const std::size_t count = name == "naive" ? std::min<std::size_t>(scene.rays.size(), 64) : scene.rays.size();
    const std::vector<Ray> rays(scene.rays.begin(), scene.rays.begin() + std::ptrdiff_t(count));
    const std::vector<Hit> hits = test::trace_closest(*accel, rays);
    const std::vector<std::uint8_t> occluded = test::trace_any(*accel, rays);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const Hit& want = expected[i];
      const Hit& got = hits[i];
      if ((want.prim != got.prim || want.t != got.t || want.u != got.u || want.v != got.v) && wrong++ < 5)
        ADD_FAILURE() << label << " " << name << " ray " << i << ": prim " << got.prim << " t " << got.t
                      << " vs reference prim " << want.prim << " t " << want.t;
      if (occluded[i] != expected_occluded[i] && wrong++ < 5)
        ADD_FAILURE() << label << " " << name << " ray " << i << ": occluded " << int(occluded[i]);
    }
    EXPECT_EQ(wrong, 0u) << label << " " << name;
  }
}

// The valid triangles of a small random scene, each followed by
// `degenerate_per_valid` triangles that can never be hit, made by `make_bad`.
template <class MakeBad>
DegenerateCase interleaved(std::size_t valid_count, std::size_t degenerate_per_valid, MakeBad&& make_bad) {
  const TriangleMesh base = gen::uniform_triangles(valid_count, 41);
  DegenerateCase scene;
  scene.mesh.positions = base.positions;
  for (std::size_t i = 0; i < base.triangle_count(); ++i) {
    add_triangle(scene, base.indices[i], true);
    for (std::size_t k = 0; k < degenerate_per_valid; ++k) make_bad(scene, base.indices[i], i * degenerate_per_valid + k);
  }
  scene.rays = rays_toward(base.bounds(), 2.0f, 4000, 1);
  return scene;
}

TEST(DegenerateInput, ZeroAreaTriangles) {
  check_case("zero area", interleaved(3000, 2, [](DegenerateCase& scene, std::array<std::uint32_t, 3> tri, std::size_t k) {
    const Vec3f a = scene.mesh.positions[tri[0]];
    switch (k % 3) {
      case 0:  // two corners the same index
        add_triangle(scene, {tri[0], tri[0], tri[1]}, false);
        break;
      case 1:  // all three the same index
        add_triangle(scene, {tri[2], tri[2], tri[2]}, false);
        break;
      default: {  // collinear, exactly: lattice points k/1024 with exact differences
        const Vec3f p(std::round(a.x * 1024) / 1024, std::round(a.y * 1024) / 1024, std::round(a.z * 1024) / 1024);
        const Vec3f d = Vec3f(float(k % 7) - 3, float(k % 5) - 2, 1) / 1024.0f;
        add_triangle(scene, p - d * 16, p, p + d * 32, false);
      }
    }
  }));
}

TEST(DegenerateInput, RepeatedVertices) {
  // Copies of existing vertices under new indices: a copied triangle is a
  // valid duplicate of the earlier one (which wins every tie), and one with a
  // corner and its copy is zero-area by position, whatever its indices.
  check_case("repeated vertices",
             interleaved(3000, 2, [](DegenerateCase& scene, std::array<std::uint32_t, 3> tri, std::size_t k) {
               const Vec3f a = scene.mesh.positions[tri[0]], b = scene.mesh.positions[tri[1]],
                           c = scene.mesh.positions[tri[2]];
               if (k % 2 == 0) {
                 add_triangle(scene, c, a, b, true);  // the same triangle, rotated corners
               } else {
                 add_triangle(scene, {tri[0], add_vertex(scene.mesh, a), tri[2]}, false);
               }
             }));
}

TEST(DegenerateInput, NanAndInfiniteCoordinates) {
  check_case("nan and inf", interleaved(3000, 3, [](DegenerateCase& scene, std::array<std::uint32_t, 3> tri,
                                                    std::size_t k) {
    Vec3f a = scene.mesh.positions[tri[0]];
    const float bad[] = {kNaN, kInf, -kInf, -kNaN};
    a[int(k % 3)] = bad[(k / 3) % 4];
    if (k % 11 == 0) {
      // Finite corners so far apart that the normal overflows: flagged too.
      add_triangle(scene, Vec3f(-3e38f, 0, 0), Vec3f(3e38f, 0, 1), Vec3f(0, 3e38f, -3e38f), false);
    } else {
      add_triangle(scene, {add_vertex(scene.mesh, a), tri[1], tri[2]}, false);
    }
  }));
}

// Random triangles whose corners all lie on z = plane_z(x, y).
template <class PlaneZ>
DegenerateCase flat_scene(std::size_t count, PlaneZ&& plane_z) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  DegenerateCase scene;
  while (scene.mesh.triangle_count() < count) {
    const float x = unit(rng), y = unit(rng);
    auto corner = [&] {
      const float cx = x + 0.05f * unit(rng), cy = y + 0.05f * unit(rng);
      return Vec3f(cx, cy, plane_z(cx, cy));
    };
    const Vec3f a = corner(), b = corner(), c = corner();
    const Vec3f n = cross(b - a, c - a);
    add_triangle(scene, a, b, c, !(n.x == 0 && n.y == 0 && n.z == 0));
  }
  scene.rays = rays_toward(scene.mesh.bounds(), 2.0f, 2000, 2);
  return scene;
}

TEST(DegenerateInput, AllTrianglesInAnAxisPlane) {
  check_case("axis plane", flat_scene(20000 / kPileScale, [](float, float) { return 0.5f; }));
}

TEST(DegenerateInput, AllTrianglesInATiltedPlane) {
  check_case("tilted plane", flat_scene(20000 / kPileScale, [](float x, float y) { return 0.3f * x - 0.7f * y + 0.1f; }));
}

TEST(DegenerateInput, AllTrianglesIdentical) {
  // A few unhittable triangles first, so the lowest valid index is not 0.
  DegenerateCase scene;
  const Vec3f a(0.1f, 0.2f, 0.3f), b(0.9f, 0.25f, 0.4f), c(0.3f, 0.8f, 0.7f);
  add_triangle(scene, a, a, b, false);
  add_triangle(scene, a, b, Vec3f(kNaN, 0, 0), false);
  const std::uint32_t shared[3] = {add_vertex(scene.mesh, a), add_vertex(scene.mesh, b), add_vertex(scene.mesh, c)};
  const std::size_t copies = 100000 / kPileScale;
  for (std::size_t i = 0; i < copies; ++i) {
    if (i % 2 == 0) {
      add_triangle(scene, {shared[0], shared[1], shared[2]}, true);  // the same indices
    } else {
      add_triangle(scene, a, b, c, true);  // the same positions, own indices
    }
  }
  scene.rays = rays_toward(scene.mesh.bounds(), 2.0f, 128, 3);
  check_case("identical x" + std::to_string(copies), scene);
  // Independently of naive: any hit is on the first copy (index 2), the
  // lowest index among hits at exactly the same distance.
  const auto accel = test::build(scene.mesh, "bvh-sah");
  for (const Hit& hit : test::trace_closest(*accel, scene.rays)) {
    if (hit.is_hit()) {
      ASSERT_EQ(hit.prim, 2u);
    }
  }
}

TEST(DegenerateInput, MillionTrianglesAtOnePointAllDegenerate) {
  DegenerateCase scene;
  const Vec3f p(0.25f, -0.5f, 0.75f);
  const std::uint32_t shared = add_vertex(scene.mesh, p);
  for (std::size_t i = 0; i < 1000000; ++i) {
    if (i % 2 == 0) {
      add_triangle(scene, {shared, shared, shared}, false);
    } else {
      add_triangle(scene, p, p, p, false);
    }
  }
  Aabb around;
  around.extend(p - Vec3f(1e-6f));
  around.extend(p + Vec3f(1e-6f));
  scene.rays = rays_toward(around, 1.0f, 256, 4);
  check_case("million degenerate at a point", scene);
}

TEST(DegenerateInput, MillionTinyValidTrianglesAtOnePoint) {
  // Corners p +- h per axis, h a multiple of 2^-24 up to 16 * 2^-24 < 1e-6;
  // every box is centred exactly on p, so all centroids are the same float.
  DegenerateCase scene;
  const Vec3f p(0.5f, 0.5f, 0.5f);
  std::mt19937 rng(6);
  std::uniform_int_distribution<int> steps(1, 16);
  for (std::size_t i = 0; i < 1000000; ++i) {
    const Vec3f h = Vec3f(float(steps(rng)), float(steps(rng)), float(steps(rng))) * 0x1p-24f;
    // Corners (-,-,-), (+,-,+), (-,+,+) then mirrored per axis by the bits of i.
    Vec3f corners[3] = {{-h.x, -h.y, -h.z}, {h.x, -h.y, h.z}, {-h.x, h.y, h.z}};
    for (int axis = 0; axis < 3; ++axis)
      if ((i >> axis) & 1)
        for (Vec3f& corner : corners) corner[axis] = -corner[axis];
    add_triangle(scene, p + corners[0], p + corners[1], p + corners[2], true);
  }
  Aabb around;
  around.extend(p - Vec3f(16 * 0x1p-24f));
  around.extend(p + Vec3f(16 * 0x1p-24f));
  // Few rays: every grid cell here holds most of the million triangles.
  std::vector<Ray> rays = rays_toward(around, 1e-5f, 48, 7);
  const std::vector<Ray> far_rays = rays_toward(around, 1.0f, 16, 8);
  rays.insert(rays.end(), far_rays.begin(), far_rays.end());
  scene.rays = rays;
  check_case("million tiny at a point", scene);
}

TEST(DegenerateInput, ValidTrianglesAmongAPileOfDegenerateOnes) {
  // 2000 valid triangles, then a pile of unhittable ones at the scene centre
  // and beyond it: zero-area, NaN, infinite, indices out of range.
  const TriangleMesh base = gen::uniform_triangles(2000, 43);
  DegenerateCase scene;
  scene.mesh.positions = base.positions;
  for (const auto& tri : base.indices) add_triangle(scene, tri, true);
  const Vec3f centre(0.5f, 0.5f, 0.5f);
  const std::uint32_t out_of_range = 0xFFFFFFF0u;
  for (std::size_t i = 0; i < 200000 / kPileScale; ++i) {
    switch (i % 4) {
      case 0: add_triangle(scene, centre, centre, centre, false); break;
      case 1: add_triangle(scene, centre, Vec3f(kNaN), centre + Vec3f(0.1f, 0, 0), false); break;
      case 2: add_triangle(scene, centre, Vec3f(kInf, 0, -kInf), centre + Vec3f(0, 0.1f, 0), false); break;
      default: add_triangle(scene, {0, 1, out_of_range}, false); break;
    }
  }
  scene.rays = rays_toward(base.bounds(), 2.0f, 4000, 9);
  check_case("valid among a pile", scene);
}

}  // namespace
}  // namespace rtaccel
