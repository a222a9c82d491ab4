// KNOWN BUGS in src/scene, found by the scene tests and fuzz/fuzz_scene_build.
// Each case is the minimal reproducer of one finding. They are DISABLED_ so
// that the suite stays green until src/scene is fixed; run them with
//   build/tests/rtaccel_core_tests --gtest_also_run_disabled_tests --gtest_filter='SceneFinding*'
// and drop the DISABLED_ prefix together with the fix.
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

// Finding 1. A commit that refits an owned mesh moves the scene's copy of
// the mesh into the refit (Scene::commit: `refits.push_back({&slot,
// std::move(mesh)})`, where `mesh` is a reference to the slot's own copy),
// leaving the slot with no vertices: the next update_vertices of the right
// size throws "mesh 0 has 0 vertices", so an owned mesh can be animated for
// one frame only. Views are not affected (their commit refits a copy).
TEST(SceneFinding, DISABLED_OwnedMeshCanBeUpdatedAfterARefit) {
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

// Finding 1, second symptom (found by fuzz_scene_build): the same move
// happens in a commit that then fails, since the pending refits are
// gathered before the instances are checked. The failed commit answers as
// before, as it must, but the mesh's pending update is gone with its copy:
// the next successful commit rebuilds the mesh from no triangles at all, and
// it disappears from the scene.
TEST(SceneFinding, DISABLED_FailedCommitKeepsAPendingOwnedMeshUpdate) {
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

// Finding 2. scene.hpp: "An instancing scene sees an instanced scene as that
// scene was at the instancing scene's own commit". A commit of the instanced
// scene that refits a mesh refits the structure in place, and that structure
// is shared with the instancing scene's commit; the instancing scene's top
// level still holds the old world box. Until the instancing scene commits
// again it sees neither the old geometry nor the new one: here the square,
// moved up by 2 and along x by 3, disappears from the top scene entirely.
// The same holds after a failed commit of the top scene, which is meant to
// leave its last commit intact.
TEST(SceneFinding, DISABLED_InstancingSceneKeepsItsCommitWhenTheInstancedSceneRefits) {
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
  // The top scene, not committed again: its last commit had the square at z = 0.
  EXPECT_TRUE(top.intersect(at_old_place).is_hit());
  EXPECT_FLOAT_EQ(top.intersect(at_old_place).t, 5.0f);
  top.commit();
  EXPECT_FLOAT_EQ(top.intersect(make_ray({3.5f, 0.5f, 5}, {0, 0, -1})).t, 3.0f);  // now it sees the move
}

// Finding 3 (found by fuzz_scene_build). A mesh whose last valid triangle
// is gone has an empty world box, which leaves the top level, and with it
// the committed entries; commit() refreshes a mesh's committed_bounds only
// from those entries, so the mesh keeps the box of its last commit with
// triangles, and the next commit that does not move it uses that box again.
// The scene then reports bounds() of geometry it no longer has, and a scene
// instancing it commits instead of refusing an empty scene. (No hit is
// lost: the structure holds no triangles, and a move that makes one valid
// again rebuilds the mesh and its box.)
TEST(SceneFinding, DISABLED_MeshWithoutValidTrianglesStaysOutOfTheBounds) {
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
