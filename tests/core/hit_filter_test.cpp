// Hit filters (rtaccel/hit_filter.hpp) on every structure and on scenes,
// against an independent answer: naive on the same mesh with the rejected
// triangles made degenerate, which is what a filter that rejects them means.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/ray_generators.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/naive/naive.hpp"
#include "rtaccel/scene.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

// Rejects every triangle whose index is odd, and counts its calls.
struct RejectOdd {
  std::atomic<std::size_t> calls{0};
  std::atomic<std::size_t> bad_candidates{0};  // a candidate outside the caller's interval

  static bool accept(const void* context, const Ray& ray, const Hit& candidate) {
    auto& self = *static_cast<RejectOdd*>(const_cast<void*>(context));
    ++self.calls;
    if (!(candidate.t >= ray.tmin && candidate.t <= ray.tmax)) ++self.bad_candidates;
    return candidate.prim % 2 == 0;
  }
  HitFilter filter() const { return {&RejectOdd::accept, this}; }
};

// The mesh with its odd triangles collapsed to a point: no ray can hit them.
TriangleMesh without_odd_triangles(const TriangleMesh& mesh) {
  TriangleMesh kept = mesh;
  for (std::size_t i = 1; i < kept.indices.size(); i += 2) kept.indices[i] = {kept.indices[i][0], kept.indices[i][0], kept.indices[i][0]};
  return kept;
}

// The naive reference is the test's cost: fewer rays under a sanitizer.
#ifdef RTACCEL_TEST_UNDER_SANITIZER
constexpr unsigned kRaysPerSide = 24;
#else
constexpr unsigned kRaysPerSide = 64;
#endif

std::vector<Ray> test_rays(const TriangleMesh& mesh, gen::RayKind kind) {
  const auto generator = test::build(mesh, "bvh-sah", 1);
  gen::RayOptions options;
  options.width = kRaysPerSide;
  options.height = kRaysPerSide;
  return gen::generate_rays(kind, mesh, *generator, options);
}

class FilterOnEveryStructure : public ::testing::TestWithParam<std::string> {};

TEST_P(FilterOnEveryStructure, AgreesWithNaiveOnTheMeshWithoutTheRejectedTriangles) {
  // A closed, displaced sphere: most primary rays hit it, under a sanitizer's few rays too.
  const TriangleMesh mesh = gen::displaced_sphere(12);  // 2,880 triangles
  const auto reference = naive::TriangleList::build(without_odd_triangles(mesh));
  for (const TriangleTest test : {TriangleTest::watertight, TriangleTest::moller_trumbore}) {
    BuildOptions options;
    options.accel = GetParam();
    options.threads = 2;
    options.triangle_test = test;
    const auto accel = make_accelerator(mesh, options);
    for (const gen::RayKind kind : {gen::RayKind::primary, gen::RayKind::diffuse, gen::RayKind::random}) {
      const std::vector<Ray> rays = test_rays(mesh, kind);
      RejectOdd reject;
      std::vector<Hit> hits(rays.size());
      std::vector<std::uint8_t> occluded(rays.size());
      accel->intersect_filtered(rays, hits, reject.filter());
      accel->occluded_filtered(rays, occluded, reject.filter());
      std::size_t reference_hits = 0, mismatches = 0;
      for (std::size_t i = 0; i < rays.size() && mismatches < 10; ++i) {
        const Hit want = test == TriangleTest::watertight ? reference.intersect<WatertightTest>(rays[i])
                                                          : reference.intersect<MollerTrumboreTest>(rays[i]);
        const bool want_occluded = test == TriangleTest::watertight ? reference.occluded<WatertightTest>(rays[i])
                                                                    : reference.occluded<MollerTrumboreTest>(rays[i]);
        reference_hits += want.is_hit();
        if (hits[i].prim != want.prim || hits[i].t != want.t || hits[i].u != want.u || hits[i].v != want.v ||
            occluded[i] != (want_occluded ? 1 : 0)) {
          ADD_FAILURE() << GetParam() << " " << gen::to_string(kind) << " ray " << i << ": prim " << hits[i].prim
                        << " t " << hits[i].t << " occluded " << int(occluded[i]) << ", naive prim " << want.prim
                        << " t " << want.t << " occluded " << want_occluded;
          ++mismatches;
        }
      }
      if (kind == gen::RayKind::primary) {
        EXPECT_GT(reference_hits, rays.size() / 10);
      }
      EXPECT_GT(reject.calls.load(), reference_hits) << "the filter saw the rejected candidates too";
      EXPECT_EQ(reject.bad_candidates.load(), 0u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Accelerators, FilterOnEveryStructure, ::testing::ValuesIn(accelerator_names()),
                         test::accel_param_name);

// The candidate's t is in the caller's units and the filter sees the
// caller's ray, also for a direction the structures rescale internally.
TEST(HitFilter, SeesTheCallersRayAndDistance) {
  TriangleMesh mesh;
  test::add_square_z(mesh, -1, -1, 1, 1, 0);
  for (const std::string& name : accelerator_names()) {
    const auto accel = test::build(mesh, name, 1);
    for (const float scale : {1.0f, 0x1p40f, 0x1p-40f}) {
      const Ray ray = test::make_ray({0.25f, 0.5f, 2.0f}, {0, 0, -scale});
      struct Seen {
        Ray ray;
        Hit candidate;
        int calls = 0;
      } seen;
      const HitFilter record{[](const void* context, const Ray& r, const Hit& candidate) {
                               auto& s = *static_cast<Seen*>(const_cast<void*>(context));
                               s.ray = r;
                               s.candidate = candidate;
                               ++s.calls;
                               return true;
                             },
                             &seen};
      Hit hit;
      accel->intersect_filtered({&ray, 1}, {&hit, 1}, record);
      const Hit plain = test::trace_closest(*accel, {ray})[0];
      ASSERT_TRUE(plain.is_hit()) << name;
      EXPECT_EQ(hit.t, plain.t) << name << " scale " << scale;
      EXPECT_EQ(hit.prim, plain.prim) << name;
      ASSERT_GE(seen.calls, 1) << name;
      EXPECT_EQ(seen.candidate.t, plain.t) << name << " scale " << scale;
      EXPECT_EQ(seen.ray.dir.z, ray.dir.z) << name;
      EXPECT_EQ(seen.ray.org.z, ray.org.z) << name;
    }
  }
}

// A scene of two meshes and an instance (of a third): the filter sees only the meshes
// marked with set_filtered (every mesh with every_mesh), with geom and inst
// filled, and the answer is the flattened scene's without the rejected
// triangles.
TEST(SceneFilter, SeesOnlyFilteredMeshesAndMatchesTheFlattenedScene) {
  const TriangleMesh a = gen::uniform_triangles(1500, 11);
  TriangleMesh b = gen::uniform_triangles(1500, 12);
  for (Vec3f& p : b.positions) p.x += 0.5f;

  auto object = std::make_shared<Scene>();
  const GeometryId object_mesh = object->add_mesh(b);
  object->set_filtered(object_mesh, true, true);
  object->commit();
  Scene world;
  const GeometryId world_mesh = world.add_mesh(a);
  world.set_filtered(world_mesh, true, true);
  const GeometryId plain_mesh = world.add_mesh(gen::uniform_triangles(500, 13));
  // The identity keeps the flattened reference exact (no transformed rays).
  world.add_instance(object, Transform3x4::identity(), 0xFFFFFFFFu, 7);
  world.commit();

  struct Rejector {
    std::atomic<std::size_t> plain_seen{0}, instanced{0};
    GeometryId plain;
    static bool accept(const void* context, const Ray&, const Hit& candidate) {
      auto& self = *static_cast<Rejector*>(const_cast<void*>(context));
      if (candidate.inst == kInvalidId && candidate.geom == self.plain) ++self.plain_seen;
      if (candidate.inst == 7) ++self.instanced;
      return candidate.prim % 2 == 0;
    }
  } rejector;
  rejector.plain = plain_mesh;

  // The flattened reference: the filtered meshes lose their odd triangles.
  TriangleMesh flat = without_odd_triangles(a);
  const auto append = [&flat](const TriangleMesh& part) {
    const auto base = static_cast<std::uint32_t>(flat.positions.size());
    for (Vec3f p : part.positions) flat.positions.push_back(p);
    for (auto t : part.indices) flat.indices.push_back({t[0] + base, t[1] + base, t[2] + base});
  };
  append(gen::uniform_triangles(500, 13));
  append(without_odd_triangles(b));
  const auto reference = naive::TriangleList::build(flat);

  gen::RayOptions options;
  options.width = 48;
  options.height = 48;
  const auto generator = test::build(flat, "bvh-sah", 1);
  const std::vector<Ray> rays = gen::generate_rays(gen::RayKind::random, flat, *generator, options);
  const SceneFilter marked{{&Rejector::accept, &rejector}, false};
  std::size_t hits = 0;
  for (const Ray& ray : rays) {
    const Hit got = world.intersect(ray, 0xFFFFFFFFu, marked);
    const Hit want = reference.intersect(ray);
    ASSERT_EQ(got.is_hit(), want.is_hit());
    hits += want.is_hit();
    if (!want.is_hit()) continue;
    EXPECT_EQ(got.t, want.t);
    EXPECT_EQ(world.occluded(ray, 0xFFFFFFFFu, marked), reference.occluded(ray));
  }
  EXPECT_GT(hits, rays.size() / 20);
  EXPECT_EQ(rejector.plain_seen.load(), 0u) << "a mesh not marked filtered was filtered";
  EXPECT_GT(rejector.instanced.load(), 0u);

  const SceneFilter every{{&Rejector::accept, &rejector}, true};
  std::size_t differs = 0;
  for (const Ray& ray : rays) differs += world.intersect(ray, 0xFFFFFFFFu, every).t != world.intersect(ray).t;
  EXPECT_GT(rejector.plain_seen.load(), 0u) << "every_mesh leaves a mesh out";
  EXPECT_GT(differs, 0u);
  EXPECT_THROW(world.intersect(rays[0], 0xFFFFFFFFu, SceneFilter{}), std::invalid_argument);
}

}  // namespace
}  // namespace rtaccel
