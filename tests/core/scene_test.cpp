// Scenes against an independent answer: the same scene flattened into one
// mesh (every instance's vertices transformed in double) and traced by naive.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/scene.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

using test::make_cube;
using test::make_ray;

// A random rotation (unit quaternion), uniform scale and translation.
Transform3x4 random_transform(std::mt19937& rng, float spread) {
  std::normal_distribution<double> normal;
  double q[4] = {normal(rng), normal(rng), normal(rng), normal(rng)};
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& c : q) c /= norm;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  std::uniform_real_distribution<double> scale(0.3, 2.0), offset(-spread, spread);
  const double s = scale(rng);
  Transform3x4 t;
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) t.m[row * 4 + column] = static_cast<float>(r[row][column] * s);
    t.m[row * 4 + 3] = static_cast<float>(offset(rng));
  }
  return t;
}

Vec3f transform_point_double(const Transform3x4& t, Vec3f p) {
  Vec3f out;
  for (int row = 0; row < 3; ++row)
    out[row] = static_cast<float>(double(t.m[row * 4]) * p.x + double(t.m[row * 4 + 1]) * p.y +
                                  double(t.m[row * 4 + 2]) * p.z + double(t.m[row * 4 + 3]));
  return out;
}

// The flattened scene: each (mesh, transform) appended; `owner` maps a
// flattened triangle back to where it came from.
struct Owner {
  std::uint32_t instance, geom, prim;
};
struct Flattened {
  TriangleMesh mesh;
  std::vector<Owner> owner;
};

void append(Flattened& flat, const TriangleMesh& mesh, const Transform3x4& t, std::uint32_t instance,
            std::uint32_t geom) {
  const auto base = static_cast<std::uint32_t>(flat.mesh.positions.size());
  for (const Vec3f& p : mesh.positions) flat.mesh.positions.push_back(transform_point_double(t, p));
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
    const auto& tri = mesh.indices[i];
    flat.mesh.indices.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
    flat.owner.push_back({instance, geom, static_cast<std::uint32_t>(i)});
  }
}

std::vector<Ray> rays_toward(const Aabb& box, std::size_t count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const Vec3f center = box.center(), extent = box.extent();
  const float radius = length(extent);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < count; ++i) {
    Vec3f from{unit(rng), unit(rng), unit(rng)};
    from = center + normalize(from) * radius;
    const Vec3f to = center + Vec3f(unit(rng) * extent.x, unit(rng) * extent.y, unit(rng) * extent.z) * 0.5f;
    rays.push_back(make_ray(from, to - from));
  }
  return rays;
}

SceneOptions options_for(const std::string& accel) {
  SceneOptions options;
  options.build.accel = accel;
  options.build.threads = 2;
  return options;
}

// The flattened naive answer is the test's cost: fewer rays under a sanitizer.
#ifdef RTACCEL_TEST_UNDER_SANITIZER
constexpr std::size_t kInstancedRays = 600;
#else
constexpr std::size_t kInstancedRays = 2000;
#endif

// Three hundred instances of two scenes (a sphere; a cube and a sphere),
// random rotations, scales and translations, and naive's answer on the
// flattened scene: computed once for every parameter.
struct InstancedCase {
  TriangleMesh sphere = gen::displaced_sphere(6);  // 720 triangles, closed
  TriangleMesh cube = make_cube(-0.5f, 0.5f);
  std::vector<Transform3x4> transforms;
  Flattened flat;
  std::vector<Ray> rays;
  std::vector<Hit> expected;

  static bool holds_pair(std::uint32_t instance) { return instance % 3 == 0; }
  static std::uint32_t id_of(std::uint32_t instance) { return 1000 + instance; }

  InstancedCase() {
    std::mt19937 rng(7);
    for (std::uint32_t i = 0; i < 300; ++i) {
      transforms.push_back(random_transform(rng, 20.0f));
      if (holds_pair(i)) {
        append(flat, cube, transforms.back(), i, 0);
        append(flat, sphere, transforms.back(), i, 1);
      } else {
        append(flat, sphere, transforms.back(), i, 0);
      }
    }
    rays = rays_toward(flat.mesh.bounds(), kInstancedRays, 11);
    expected = test::trace_closest(*test::build(flat.mesh, "naive", 2), rays);
  }
};

const InstancedCase& instanced_case() {
  static const InstancedCase instance;
  return instance;
}

class InstancedScene : public ::testing::TestWithParam<std::string> {};

TEST_P(InstancedScene, AgreesWithFlattenedNaive) {
  const InstancedCase& scene_case = instanced_case();
  const auto& [sphere, cube, transforms, flat, rays, expected] = std::tie(
      scene_case.sphere, scene_case.cube, scene_case.transforms, scene_case.flat, scene_case.rays, scene_case.expected);
  auto sphere_scene = std::make_shared<Scene>(options_for(GetParam()));
  sphere_scene->add_mesh(sphere);
  sphere_scene->commit();
  auto pair_scene = std::make_shared<Scene>(options_for(GetParam()));
  pair_scene->add_mesh(cube);
  pair_scene->add_mesh(sphere);
  pair_scene->commit();
  Scene world(options_for(GetParam()));
  for (std::uint32_t i = 0; i < transforms.size(); ++i)
    world.add_instance(InstancedCase::holds_pair(i) ? pair_scene : sphere_scene, transforms[i], 0xFFFFFFFFu,
                       InstancedCase::id_of(i));
  world.commit();
  EXPECT_EQ(world.stats().instances, 300u);
  EXPECT_EQ(world.stats().triangles, 0u);
  EXPECT_EQ(world.stats().instanced_triangles, flat.mesh.triangle_count());

  std::vector<Hit> hits(rays.size());
  world.intersect(rays, hits);

  std::size_t differ = 0, hit_count = 0;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    const Hit& e = expected[r];
    const Hit& h = hits[r];
    hit_count += e.is_hit();
    if (!e.is_hit()) {
      differ += h.is_hit();
      continue;
    }
    const Owner& owner = flat.owner[e.prim];
    const bool same = h.is_hit() && h.inst == InstancedCase::id_of(owner.instance) && h.prim == owner.prim &&
                      h.geom == owner.geom && std::fabs(h.t - e.t) <= 1e-5f * std::fabs(e.t);
    differ += !same;
  }
  EXPECT_GT(hit_count, rays.size() / 10);
  // Grazing hits at shared edges may resolve to the neighbour by rounding.
  EXPECT_LE(differ, rays.size() / 500) << differ << " of " << rays.size() << " rays differ";
  std::cout << "[ scene    ] " << GetParam() << ": " << differ << " of " << rays.size() << " rays differ from flattened naive ("
            << hit_count << " hits)\n";

  // Any hit agrees with the flattened closest hit's existence.
  std::vector<std::uint8_t> blocked(rays.size());
  world.occluded(rays, blocked);
  std::size_t occlusion_differ = 0;
  for (std::size_t r = 0; r < rays.size(); ++r) occlusion_differ += (blocked[r] != 0) != expected[r].is_hit();
  EXPECT_LE(occlusion_differ, rays.size() / 500);

  // The single-ray query answers as the batch.
  for (std::size_t r = 0; r < 200; ++r) {
    const Hit single = world.intersect(rays[r]);
    EXPECT_EQ(single.prim, hits[r].prim);
    EXPECT_EQ(single.inst, hits[r].inst);
    EXPECT_EQ(single.t, hits[r].t);
  }
}

INSTANTIATE_TEST_SUITE_P(Accels, InstancedScene, ::testing::Values("bvh8", "bvh-sah", "grid", "naive"),
                         test::accel_param_name);

TEST(Scene, OwnMeshesMatchOneMergedMeshExactly) {
  // Meshes placed directly (no instance) give exactly naive's answer on the merged mesh.
  const TriangleMesh a = gen::uniform_triangles(3000, 1), b = gen::clustered_triangles(3000, 2);
  Scene scene(options_for("bvh8"));
  EXPECT_EQ(scene.add_mesh(a), 0u);
  EXPECT_EQ(scene.add_mesh(b), 1u);
  scene.commit();
  Flattened flat;
  append(flat, a, Transform3x4::identity(), 0, 0);
  append(flat, b, Transform3x4::identity(), 0, 1);
  const auto naive = test::build(flat.mesh, "naive");
  const std::vector<Ray> rays = rays_toward(flat.mesh.bounds(), 5000, 3);
  const std::vector<Hit> expected = test::trace_closest(*naive, rays);
  std::vector<Hit> hits(rays.size());
  scene.intersect(rays, hits);
  for (std::size_t r = 0; r < rays.size(); ++r) {
    ASSERT_EQ(hits[r].is_hit(), expected[r].is_hit()) << r;
    if (!expected[r].is_hit()) continue;
    const Owner& owner = flat.owner[expected[r].prim];
    EXPECT_EQ(hits[r].geom, owner.geom);
    EXPECT_EQ(hits[r].prim, owner.prim);
    EXPECT_EQ(hits[r].inst, kInvalidId);
    EXPECT_EQ(hits[r].t, expected[r].t);
    EXPECT_EQ(hits[r].u, expected[r].u);
  }
}

TEST(Scene, MasksDisableRemove) {
  auto cube_scene = std::make_shared<Scene>();
  cube_scene->add_mesh(make_cube(-1, 1));
  cube_scene->commit();
  Scene world;
  Transform3x4 near_t, far_t;
  near_t.m[11] = -5.0f;  // z = -5
  far_t.m[11] = -10.0f;
  const GeometryId near_id = world.add_instance(cube_scene, near_t, 0x1u, 1);
  world.add_instance(cube_scene, far_t, 0x2u, 2);
  world.commit();
  const Ray ray = make_ray({0, 0, 0}, {0, 0, -1});
  EXPECT_EQ(world.intersect(ray).inst, 1u);
  EXPECT_FLOAT_EQ(world.intersect(ray).t, 4.0f);
  EXPECT_EQ(world.intersect(ray, 0x2u).inst, 2u);
  EXPECT_FLOAT_EQ(world.intersect(ray, 0x2u).t, 9.0f);
  EXPECT_FALSE(world.intersect(ray, 0x4u).is_hit());
  EXPECT_FALSE(world.occluded(ray, 0x4u));
  EXPECT_TRUE(world.occluded(ray, 0x2u));

  world.disable(near_id);
  world.commit();
  EXPECT_EQ(world.intersect(ray).inst, 2u);
  world.enable(near_id);
  world.commit();
  EXPECT_EQ(world.intersect(ray).inst, 1u);
  world.remove(near_id);
  world.commit();
  EXPECT_EQ(world.intersect(ray).inst, 2u);
  EXPECT_THROW(world.set_transform(near_id, near_t), SceneError);

  // A changed transform moves the instance at the next commit only.
  Transform3x4 closer = far_t;
  closer.m[11] = -3.0f;
  world.set_transform(1, closer);
  EXPECT_FLOAT_EQ(world.intersect(ray).t, 9.0f);
  world.commit();
  EXPECT_FLOAT_EQ(world.intersect(ray).t, 2.0f);
}

TEST(Scene, BadInputIsAClearErrorAndLosesNothing) {
  auto cube_scene = std::make_shared<Scene>();
  const GeometryId cube = cube_scene->add_mesh(make_cube(-1, 1));
  Scene world;
  // An instance of an uncommitted scene fails the commit, naming the instance.
  world.add_instance(cube_scene, Transform3x4::identity(), 0xFFFFFFFFu, 9);
  try {
    world.commit();
    FAIL() << "commit of an instance of an uncommitted scene";
  } catch (const SceneError& error) {
    EXPECT_NE(std::string(error.what()).find("instance 0"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(world.committed());
  EXPECT_THROW(world.intersect(make_ray({0, 0, 5}, {0, 0, -1})), SceneError);
  cube_scene->commit();
  world.commit();
  const Ray ray = make_ray({0, 0, 5}, {0, 0, -1});
  EXPECT_FLOAT_EQ(world.intersect(ray).t, 4.0f);

  Transform3x4 singular;
  singular.m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0};
  EXPECT_THROW(world.set_transform(0, singular), SceneError);
  Transform3x4 nan_transform;
  nan_transform.m[5] = std::nanf("");
  EXPECT_THROW(world.set_transform(0, nan_transform), SceneError);
  Transform3x4 infinite;
  infinite.m[3] = INFINITY;
  EXPECT_THROW(world.add_instance(cube_scene, infinite), SceneError);
  EXPECT_THROW(cube_scene->update_vertices(cube, std::vector<Vec3f>(3)), SceneError);
  EXPECT_THROW(world.update_vertices(0, std::vector<Vec3f>(8)), SceneError);  // an instance, not a mesh
  EXPECT_THROW(world.set_mask(42, 1), SceneError);
  EXPECT_FLOAT_EQ(world.intersect(ray).t, 4.0f);  // nothing was lost

  // Nesting: a scene with instances cannot be instanced; an empty scene neither.
  auto holder = std::make_shared<Scene>();
  holder->add_instance(cube_scene, Transform3x4::identity());
  holder->commit();
  Scene top;
  top.add_instance(holder, Transform3x4::identity());
  EXPECT_THROW(top.commit(), SceneError);
  auto empty = std::make_shared<Scene>();
  empty->commit();
  Scene over_empty;
  over_empty.add_instance(empty, Transform3x4::identity());
  EXPECT_THROW(over_empty.commit(), SceneError);

  std::vector<Hit> hits(2);
  std::vector<Ray> rays(2, ray);
  std::vector<std::uint32_t> masks(3, 1);
  EXPECT_THROW(world.intersect(rays, hits, masks), std::invalid_argument);
}

TEST(Scene, MeshViewReadsTheCallersStridedArrays) {
  // Vertices with a fourth float of padding, indices with a fourth word.
  const TriangleMesh cube = make_cube(-1, 1);
  std::vector<float> vertices;
  for (const Vec3f& p : cube.positions) vertices.insert(vertices.end(), {p.x, p.y, p.z, 99.0f});
  std::vector<std::uint32_t> indices;
  for (const auto& tri : cube.indices) indices.insert(indices.end(), {tri[0], tri[1], tri[2], 0xDEADu});
  MeshView view;
  view.vertices = vertices.data();
  view.vertex_count = cube.positions.size();
  view.vertex_stride = 16;
  view.indices = indices.data();
  view.triangle_count = cube.indices.size();
  view.index_stride = 16;
  Scene scene;
  const GeometryId id = scene.add_mesh(view);
  scene.commit();
  const Ray ray = make_ray({0, 0, 5}, {0, 0, -1});
  EXPECT_FLOAT_EQ(scene.intersect(ray).t, 4.0f);
  // Move the caller's vertices up by 1 and tell the scene.
  for (std::size_t i = 0; i < cube.positions.size(); ++i) vertices[i * 4 + 2] += 1.0f;
  EXPECT_FLOAT_EQ(scene.intersect(ray).t, 4.0f);  // not before the commit
  scene.vertices_changed(id);
  scene.commit();
  EXPECT_FLOAT_EQ(scene.intersect(ray).t, 3.0f);
  EXPECT_EQ(scene.stats().refits, 1u);

  MeshView bad = view;
  bad.vertex_stride = 8;
  EXPECT_THROW(scene.add_mesh(bad), SceneError);
  bad = view;
  bad.indices = nullptr;
  EXPECT_THROW(scene.add_mesh(bad), SceneError);
}

TEST(Scene, UserGeometrySpheresAgainstClosedForm) {
  // Spheres of radius 1 at x = 0, 3, 6, ...: the ray along +x from x = -5 hits the first at t = 4.
  constexpr int kSpheres = 50;
  UserGeometry spheres;
  spheres.primitive_count = kSpheres;
  spheres.bounds = [](std::uint32_t i) {
    const float x = 3.0f * static_cast<float>(i);
    return Aabb{{x - 1, -1, -1}, {x + 1, 1, 1}};
  };
  spheres.intersect = [](const Ray& ray, std::uint32_t i, Hit& hit) {
    const Vec3f center{3.0f * static_cast<float>(i), 0, 0};
    const Vec3f oc = ray.org - center;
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
  Scene scene;
  const GeometryId id = scene.add_user_geometry(spheres);
  scene.commit();
  const Hit hit = scene.intersect(make_ray({-5, 0, 0}, {1, 0, 0}));
  EXPECT_EQ(hit.geom, id);
  EXPECT_EQ(hit.prim, 0u);
  EXPECT_NEAR(hit.t, 4.0f, 1e-5f);
  // From the far side, along -x: the last sphere first.
  const Hit back = scene.intersect(make_ray({3.0f * kSpheres + 5, 0, 0}, {-1, 0, 0}));
  EXPECT_EQ(back.prim, static_cast<std::uint32_t>(kSpheres - 1));
  EXPECT_NEAR(back.t, 7.0f, 1e-4f);
  // Between spheres 2 and 3, going up: a miss; going along x from there: sphere 3 at t = 0.5.
  EXPECT_FALSE(scene.occluded(make_ray({7.5f, 0, 0}, {0, 1, 0}, 0.0f, 100.0f)));
  const Hit mid = scene.intersect(make_ray({7.5f, 0, 0}, {1, 0, 0}));
  EXPECT_EQ(mid.prim, 3u);
  EXPECT_NEAR(mid.t, 0.5f, 1e-5f);
  EXPECT_TRUE(scene.occluded(make_ray({7.5f, 0, 0}, {1, 0, 0})));

  // Instanced: the same spheres moved by +10 in z.
  auto sphere_scene = std::make_shared<Scene>();
  sphere_scene->add_user_geometry(spheres);
  sphere_scene->commit();
  Scene world;
  Transform3x4 up;
  up.m[11] = 10.0f;
  world.add_instance(sphere_scene, up, 0xFFFFFFFFu, 5);
  world.commit();
  const Hit through = world.intersect(make_ray({6, 0, 20}, {0, 0, -1}));
  EXPECT_EQ(through.inst, 5u);
  EXPECT_EQ(through.prim, 2u);
  EXPECT_NEAR(through.t, 9.0f, 1e-5f);
}

}  // namespace
}  // namespace rtaccel

namespace rtaccel {
namespace {

TEST(Scene, OneMeshBatchesAnswerAsTheSingleRayWalk) {
  // A scene that is one mesh (directly, or one instance of a one-mesh scene)
  // traces batches straight through the mesh's structure; the single-ray
  // query always takes the general walk. Both must agree to the bit.
  const TriangleMesh sphere = gen::displaced_sphere(10);
  auto object = std::make_shared<Scene>(options_for("bvh8"));
  object->add_mesh(sphere);
  object->commit();
  std::mt19937 rng(3);
  for (const bool transformed : {false, true}) {
    Scene world(options_for("bvh8"));
    world.add_instance(object, transformed ? random_transform(rng, 3.0f) : Transform3x4::identity(), 0xFFFFFFFFu, 4);
    world.commit();
    std::vector<Ray> rays = rays_toward(world.bounds(), 3000, 5);
    rays[0].dir = {std::nanf(""), 0, 0};  // degenerate rays miss on both paths
    rays[1].tmin = 2 * rays[1].tmax;
    std::vector<Hit> hits(rays.size());
    world.intersect(rays, hits);
    std::vector<std::uint8_t> blocked(rays.size());
    world.occluded(rays, blocked);
    std::size_t hit_count = 0;
    for (std::size_t r = 0; r < rays.size(); ++r) {
      const Hit single = world.intersect(rays[r]);
      hit_count += single.is_hit();
      ASSERT_EQ(single.prim, hits[r].prim) << r;
      ASSERT_EQ(single.t, hits[r].t) << r;
      ASSERT_EQ(single.u, hits[r].u) << r;
      ASSERT_EQ(single.geom, hits[r].geom) << r;
      ASSERT_EQ(single.inst, hits[r].inst) << r;
      ASSERT_EQ(world.occluded(rays[r]), blocked[r] != 0) << r;
    }
    EXPECT_GT(hit_count, rays.size() / 4);
    EXPECT_FALSE(hits[0].is_hit());
    EXPECT_FALSE(hits[1].is_hit());
  }
}

}  // namespace
}  // namespace rtaccel
