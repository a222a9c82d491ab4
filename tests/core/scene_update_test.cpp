// Updates across commits: an owned mesh animated over several frames, a
// failed commit that keeps a pending update, and the commit order between an
// instanced scene and the scene instancing it.
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "rtaccel/scene.hpp"
#include "test_support.hpp"

namespace rtaccel {
namespace {

using test::make_ray;

TriangleMesh unit_square() {
  TriangleMesh mesh;
  test::add_square_z(mesh, 0, 0, 1, 1, 0);
  return mesh;
}

// Each frame refits the scene's own copy, which stays the mesh to update next.
TEST(SceneUpdate, OwnedMeshRefitsFrameAfterFrame) {
  Scene scene;
  const TriangleMesh square = unit_square();
  const GeometryId id = scene.add_mesh(square);
  scene.commit();
  const Ray down = make_ray({0.25f, 0.25f, 5}, {0, 0, -1});
  std::vector<Vec3f> moved = square.positions;
  for (int frame = 1; frame <= 2; ++frame) {
    for (Vec3f& p : moved) p.z += 1;
    ASSERT_NO_THROW(scene.update_vertices(id, moved)) << "frame " << frame;
    scene.commit();
    EXPECT_EQ(scene.stats().refits, 1u) << "frame " << frame;
    EXPECT_FLOAT_EQ(scene.intersect(down).t, 5.0f - static_cast<float>(frame)) << "frame " << frame;
  }
}

// A commit that fails (here on an instance of a scene never committed)
// answers as before and keeps the mesh's pending update for the next one.
TEST(SceneUpdate, FailedCommitKeepsAPendingOwnedMeshUpdate) {
  Scene scene;
  const TriangleMesh square = unit_square();
  const GeometryId id = scene.add_mesh(square);
  scene.commit();
  std::vector<Vec3f> moved = square.positions;
  for (Vec3f& p : moved) p.z += 1;
  scene.update_vertices(id, moved);
  const GeometryId bad = scene.add_instance(std::make_shared<Scene>(), Transform3x4::identity());
  EXPECT_THROW(scene.commit(), SceneError);  // an instance of a scene never committed
  const Ray down = make_ray({0.25f, 0.25f, 5}, {0, 0, -1});
  EXPECT_FLOAT_EQ(scene.intersect(down).t, 5.0f);  // the last commit, intact
  scene.remove(bad);
  scene.commit();
  EXPECT_EQ(scene.stats().triangles, 2u);
  EXPECT_FLOAT_EQ(scene.intersect(down).t, 4.0f);  // the update, applied
}

// The documented order: commit the instanced scene, then the scene
// instancing it, which then sees the moved geometry at its new place.
TEST(SceneUpdate, InstancingSceneSeesTheRefitAfterItsOwnCommit) {
  std::vector<float> vertices = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const std::vector<std::uint32_t> indices = {0, 1, 2, 0, 2, 3};
  MeshView view;
  view.vertices = vertices.data();
  view.vertex_count = 4;
  view.indices = indices.data();
  view.triangle_count = 2;
  auto child = std::make_shared<Scene>();
  const GeometryId id = child->add_mesh(view);
  child->commit();
  Scene top;
  top.add_instance(child, Transform3x4::identity(), 0xFFFFFFFFu, 7);
  top.commit();
  const Ray at_old_place = make_ray({0.5f, 0.5f, 5}, {0, 0, -1});
  ASSERT_FLOAT_EQ(top.intersect(at_old_place).t, 5.0f);

  for (std::size_t v = 0; v < vertices.size(); v += 3) vertices[v] += 3, vertices[v + 2] += 2;
  child->vertices_changed(id);
  child->commit();
  ASSERT_EQ(child->stats().refits, 1u);
  top.commit();
  EXPECT_FALSE(top.intersect(at_old_place).is_hit());
  const Hit moved = top.intersect(make_ray({3.5f, 0.5f, 5}, {0, 0, -1}));
  EXPECT_FLOAT_EQ(moved.t, 3.0f);
  EXPECT_EQ(moved.inst, 7u);
}

// A mesh whose every triangle became degenerate leaves the scene's bounds,
// commit after commit, and an instance of the scene that holds nothing else
// is refused as an instance of an empty scene.
TEST(SceneUpdate, MeshWithoutValidTrianglesStaysOutOfTheBounds) {
  auto scene = std::make_shared<Scene>();
  const GeometryId id = scene->add_mesh(unit_square());
  scene->commit();
  scene->update_vertices(id, std::vector<Vec3f>(4, Vec3f{0.5f, 0.5f, 0.0f}));  // every triangle degenerate
  scene->commit();
  EXPECT_TRUE(scene->bounds().is_empty());
  scene->commit();  // nothing changed
  EXPECT_TRUE(scene->bounds().is_empty());
  Scene top;
  top.add_instance(scene, Transform3x4::identity());
  EXPECT_THROW(top.commit(), SceneError);  // an empty scene
}

}  // namespace
}  // namespace rtaccel

namespace rtaccel {
namespace {

// set_rebuild_policy governs the commits after it: a moved mesh refits
// under the default policy, is rebuilt under always_rebuild, and answers
// the same either way; a growth below 1 is refused and changes nothing.
TEST(SceneUpdate, RebuildPolicyChangesForTheNextCommits) {
  Scene scene;
  TriangleMesh square;
  test::add_square_z(square, 0, 0, 1, 1, 0);
  const GeometryId id = scene.add_mesh(square);
  scene.commit();
  const Ray down = test::make_ray({0.25f, 0.25f, 5}, {0, 0, -1});
  std::vector<Vec3f> moved = square.positions;
  for (Vec3f& p : moved) p.z += 1;
  scene.update_vertices(id, moved);
  scene.commit();
  EXPECT_EQ(scene.stats().refits, 1u);
  EXPECT_EQ(scene.stats().rebuilds, 0u);

  RebuildPolicy rebuild;
  rebuild.mode = RebuildPolicy::Mode::always_rebuild;
  scene.set_rebuild_policy(rebuild);
  for (Vec3f& p : moved) p.z += 1;
  scene.update_vertices(id, moved);
  scene.commit();
  EXPECT_EQ(scene.stats().refits, 0u);
  EXPECT_EQ(scene.stats().rebuilds, 1u);
  EXPECT_FLOAT_EQ(scene.intersect(down).t, 3.0f);

  RebuildPolicy bad;
  bad.max_sah_growth = 0.5;
  EXPECT_THROW(scene.set_rebuild_policy(bad), InvalidOptions);
  EXPECT_EQ(scene.options().rebuild.mode, RebuildPolicy::Mode::always_rebuild);
}

}  // namespace
}  // namespace rtaccel
