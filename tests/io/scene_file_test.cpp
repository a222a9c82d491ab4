// Scene files: the JSON contract of docs/file-formats.md (every field, its
// defaults and each bad-input message), glTF node hierarchies read through
// Assimp, and build_scene's hits against naive on the flattened mesh.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "io_test_support.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/mesh_import.hpp"
#include "rtaccel/io/scene_file.hpp"

namespace rtaccel::io::test {
namespace {

using Matrix = std::array<float, 12>;
constexpr Matrix kIdentity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

TriangleMesh one_triangle(Vec3f a, Vec3f b, Vec3f c) {
  TriangleMesh mesh;
  mesh.positions = {a, b, c};
  mesh.indices = {{0, 1, 2}};
  return mesh;
}

void write_text(const fs::path& file, const std::string& text) { write_bytes(file, text); }

// ---- valid JSON -------------------------------------------------------------

TEST(SceneJson, ReadsMeshesInstancesAndDefaults) {
  TempDir dir;
  fs::create_directories(dir / "sub/meshes");
  write_obj(one_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), dir / "sub/meshes/tri.obj");
  // Paths are relative to the JSON file's folder, also inside a subdivided spec.
  write_text(dir / "sub/scene.json", R"({
    "meshes": [{"file": "meshes/tri.obj"}, {"spec": "uniform:50:3"}, {"spec": "subdivided:1:meshes/tri.obj"}],
    "instances": [
      {"mesh": 1, "transform": [2,0,0,1, 0,2,0,-3, 0,0,2,0.5], "id": 7, "mask": 3},
      {"mesh": 0},
      {"mesh": 0, "id": 0, "mask": 4294967295, "transform": [0,-1,0,0, 1,0,0,0, 0,0,1,0]}
    ]})");
  const SceneDescription scene = load_scene_file(dir / "sub/scene.json");

  ASSERT_EQ(scene.meshes.size(), 3u);
  EXPECT_TRIANGLES(scene.meshes[0], (std::vector<Corners>{{Vec3f{0, 0, 0}, Vec3f{1, 0, 0}, Vec3f{0, 1, 0}}}));
  const TriangleMesh uniform = gen::load_mesh("uniform:50:3");
  EXPECT_EQ(scene.meshes[1].positions, uniform.positions);
  EXPECT_EQ(scene.meshes[1].indices, uniform.indices);
  EXPECT_EQ(scene.meshes[2].triangle_count(), 4u);

  ASSERT_EQ(scene.instances.size(), 3u);
  EXPECT_EQ(scene.instances[0].mesh, 1u);
  EXPECT_EQ(scene.instances[0].object_to_world.m, (Matrix{2, 0, 0, 1, 0, 2, 0, -3, 0, 0, 2, 0.5f}));
  EXPECT_EQ(scene.instances[0].id, 7u);
  EXPECT_EQ(scene.instances[0].mask, 3u);
  // Defaults: identity, the instance's index, all mask bits.
  EXPECT_EQ(scene.instances[1].mesh, 0u);
  EXPECT_EQ(scene.instances[1].object_to_world.m, kIdentity);
  EXPECT_EQ(scene.instances[1].id, 1u);
  EXPECT_EQ(scene.instances[1].mask, 0xFFFFFFFFu);
  EXPECT_EQ(scene.instances[2].id, 0u);
  EXPECT_EQ(scene.instances[2].mask, 0xFFFFFFFFu);
  EXPECT_EQ(scene.instances[2].object_to_world.m, (Matrix{0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0}));
}

TEST(SceneJson, EmptySceneAndExtensionCase) {
  TempDir dir;
  write_text(dir / "EMPTY.JSON", R"({"meshes": [], "instances": []})");
  const SceneDescription scene = load_scene_file(dir / "EMPTY.JSON");
  EXPECT_TRUE(scene.meshes.empty());
  EXPECT_TRUE(scene.instances.empty());
  const BuiltScene built = build_scene(scene);
  EXPECT_EQ(built.scene->stats().instances, 0u);
  EXPECT_FALSE(built.scene->intersect(Ray{{0, 0, -1}, 0, {0, 0, 1}}).is_hit());
}

// ---- bad JSON: one message per mistake ---------------------------------------

struct BadCase {
  const char* json;
  std::vector<std::string_view> words;
};

class SceneJsonErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneJsonErrors, NamesTheFileAndTheField) {
  TempDir dir;
  write_obj(one_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), dir / "tri.obj");
  const fs::path file = dir / "scene.json";
  write_text(file, GetParam().json);
  try {
    load_scene_file(file);
    ADD_FAILURE() << "no IoError for " << GetParam().json;
  } catch (const IoError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;
    for (std::string_view w : GetParam().words)
      EXPECT_NE(message.find(w), std::string::npos) << "message lacks \"" << w << "\": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// A valid mesh list for the instance cases.
#define MESHES R"("meshes": [{"file": "tri.obj"}])"

INSTANTIATE_TEST_SUITE_P(
    Cases, SceneJsonErrors,
    ::testing::Values(
        BadCase{"", {"empty file"}},
        BadCase{R"({"meshes": [})", {"not valid JSON: parse error at line 1, column 13"}},
        BadCase{R"([1, 2])", {"expected a JSON object", "got an array of 2"}},
        BadCase{R"({"meshes": [], "instances": [], "camera": 1})",
                {"the top level: unknown key \"camera\" (known: \"meshes\", \"instances\")"}},
        BadCase{R"({"instances": []})", {"no \"meshes\" array"}},
        BadCase{R"({"meshes": [], "instances": [], "meshes": []})", {"a JSON object has the key \"meshes\" twice"}},
        BadCase{R"({"meshes": {}, "instances": []})", {"\"meshes\": expected an array, got an object"}},
        BadCase{R"({"meshes": []})", {"no \"instances\" array"}},
        BadCase{R"({"meshes": [], "instances": 3})", {"\"instances\": expected an array, got 3"}},
        BadCase{R"({"meshes": [3], "instances": []})",
                {"meshes[0]: expected an object with \"file\" or \"spec\", got 3"}},
        BadCase{R"({"meshes": [{}], "instances": []})", {"meshes[0]: needs \"file\" (a mesh file) or \"spec\""}},
        BadCase{R"({"meshes": [{"file": "tri.obj", "spec": "uniform:5"}], "instances": []})",
                {"meshes[0]: has both \"file\" and \"spec\""}},
        BadCase{R"({"meshes": [{"path": "tri.obj"}], "instances": []})",
                {"meshes[0]: unknown key \"path\" (known: \"file\", \"spec\")"}},
        BadCase{R"({"meshes": [{"file": 3}], "instances": []})", {"meshes[0].file: expected a string, got 3"}},
        BadCase{R"({"meshes": [{"file": ""}], "instances": []})", {"meshes[0].file: empty string"}},
        BadCase{R"({"meshes": [{"file": "tri.obj"}, {"file": "no-such.obj"}], "instances": []})",
                {"meshes[1].file: ", "no-such.obj: cannot open for reading: no such file"}},
        BadCase{R"({"meshes": [{"spec": "tri.obj"}], "instances": []})",
                {"meshes[0].spec: \"tri.obj\" is not a generated-mesh spec", "give a mesh file as \"file\""}},
        BadCase{R"({"meshes": [{"spec": "uniform:abc"}], "instances": []})",
                {"meshes[0].spec: bad scene spec \"uniform:abc\""}},
        BadCase{R"({"meshes": [{"spec": "subdivided:1:no-such.off"}], "instances": []})",
                {"meshes[0].spec: ", "no-such.off"}},
        BadCase{R"({)" MESHES R"(, "instances": [7]})", {"instances[0]: expected an object, got 7"}},
        BadCase{R"({)" MESHES R"(, "instances": [{}]})", {"instances[0]: no \"mesh\""}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0}, {"mesh": 1}]})",
                {"instances[1].mesh: 1 is out of range: the file has 1 mesh"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": -1}]})",
                {"instances[0].mesh: expected a mesh index (an integer from 0), got -1"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": "0"}]})",
                {"instances[0].mesh: expected a mesh index (an integer from 0), got \"0\""}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transfrom": []}]})",
                {"instances[0]: unknown key \"transfrom\" (known: \"mesh\", \"transform\", \"id\", \"mask\")"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transform": [1,0,0,0, 0,1,0,0, 0,0,1]}]})",
                {"instances[0].transform: expected an array of 12 numbers (a row-major 3x4 matrix), got an array of "
                 "11"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transform": "identity"}]})",
                {"instances[0].transform: expected an array of 12 numbers", "got \"identity\""}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transform": [1,0,0,"x", 0,1,0,0, 0,0,1,0]}]})",
                {"instances[0].transform[3]: expected a number, got \"x\""}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transform": [1e39,0,0,0, 0,1,0,0, 0,0,1,0]}]})",
                {"instances[0].transform[0]: 1e+39 is outside the float range"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transform": [1,0,0,0, 0,1,0,0, 0,0,0,5]}]})",
                {"instances[0].transform: is singular"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transform": [1,2,3,0, 2,4,6,0, 0,0,1,0]}]})",
                {"instances[0].transform: is singular"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "transform": [1e-39,0,0,0, 0,1e-39,0,0, 0,0,1e-39,0]}]})",
                {"instances[0].transform: has an inverse outside the float range"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "id": -1}]})",
                {"instances[0].id: expected an integer from 0 to 4294967294, got -1"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "id": 1.5}]})",
                {"instances[0].id: expected an integer from 0 to 4294967294, got 1.5"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "id": 4294967295}]})",
                {"instances[0].id: expected an integer from 0 to 4294967294, got 4294967295"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "mask": 4294967296}]})",
                {"instances[0].mask: expected an integer from 0 to 4294967295, got 4294967296"}},
        BadCase{R"({)" MESHES R"(, "instances": [{"mesh": 0, "mask": "all"}]})",
                {"instances[0].mask: expected an integer from 0 to 4294967295, got \"all\""}},
        // The instances are checked before any mesh is loaded.
        BadCase{R"({"meshes": [{"file": "no-such.obj"}], "instances": [{"mesh": 2}]})",
                {"instances[0].mesh: 2 is out of range: the file has 1 mesh"}}));

TEST(SceneJson, MissingFileAndDirectory) {
  TempDir dir;
  expect_io_error([&] { load_scene_file(dir / "none.json"); }, dir / "none.json", {"no such file"});
  fs::create_directories(dir / "folder.json");
  expect_io_error([&] { load_scene_file(dir / "folder.json"); }, dir / "folder.json", {"directory"});
}

// ---- glTF node hierarchies ---------------------------------------------------

std::string base64(const std::string& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t chunk = 0;
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    for (std::size_t k = 0; k < 3; ++k)
      chunk = chunk << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? alphabet[(chunk >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

// A glTF 2.0 file with one mesh (one triangle, no index buffer) and the
// given nodes and root nodes, its buffer inline as a data URI.
std::string gltf_with_nodes(const std::string& nodes, const std::string& roots) {
  std::string buffer;
  for (float f : {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}) put_f32(buffer, f);
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": )" + roots +
         R"(}], "nodes": )" + nodes + R"(, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],)" +
         R"( "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",)" +
         R"( "min": [0, 0, 0], "max": [1, 1, 0]}],)" +
         R"( "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],)" +
         R"( "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" + base64(buffer) +
         R"("}]})";
}

TEST(SceneGltf, TwoNodesOfOneMeshGiveTwoInstancesWithWorldTransforms) {
  TempDir dir;
  // Node 0: the mesh moved by (10, 0, 0). Node 1 scales by 2 and holds node
  // 2, whose matrix (column-major, as glTF writes it) turns 90 degrees about
  // z and moves by (0, 5, 0): node 2's world transform is 2 * that, the
  // translation included.
  const std::string nodes = R"([
    {"name": "moved", "mesh": 0, "translation": [10, 0, 0]},
    {"name": "parent", "scale": [2, 2, 2], "children": [2]},
    {"name": "turned", "mesh": 0, "matrix": [0,1,0,0, -1,0,0,0, 0,0,1,0, 0,5,0,1]}])";
  write_text(dir / "two.gltf", gltf_with_nodes(nodes, "[0, 1]"));
  const SceneDescription scene = load_scene_file(dir / "two.gltf");

  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_TRIANGLES(scene.meshes[0], (std::vector<Corners>{{Vec3f{0, 0, 0}, Vec3f{1, 0, 0}, Vec3f{0, 1, 0}}}));
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_EQ(scene.instances[0].mesh, 0u);
  EXPECT_EQ(scene.instances[1].mesh, 0u);
  EXPECT_EQ(scene.instances[0].id, 0u);
  EXPECT_EQ(scene.instances[1].id, 1u);
  EXPECT_EQ(scene.instances[0].mask, 0xFFFFFFFFu);
  const auto near = [](const Matrix& actual, const Matrix& expected) {
    for (int k = 0; k < 12; ++k)
      if (!(std::fabs(actual[k] - expected[k]) <= 1e-6f)) return false;
    return true;
  };
  EXPECT_TRUE(near(scene.instances[0].object_to_world.m, {1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0}));
  EXPECT_TRUE(near(scene.instances[1].object_to_world.m, {0, -2, 0, 0, 2, 0, 0, 10, 0, 0, 2, 0}));

  // Traced: a ray down the z axis through each placed copy hits it.
  const BuiltScene built = build_scene(scene);
  EXPECT_EQ(built.scene->stats().instances, 2u);
  const Hit first = built.to_file_hit(built.scene->intersect(Ray{{10.2f, 0.2f, 5}, 0, {0, 0, -1}}));
  EXPECT_TRUE(first.is_hit());
  EXPECT_EQ(first.inst, 0u);
  EXPECT_FLOAT_EQ(first.t, 5.0f);
  // (0.2, 0.2) of the mesh lies at 2 * Rz(90) (0.2, 0.2) + (0, 10) = (-0.4, 10.4).
  const Hit second = built.to_file_hit(built.scene->intersect(Ray{{-0.4f, 10.4f, 5}, 0, {0, 0, -1}}));
  EXPECT_TRUE(second.is_hit());
  EXPECT_EQ(second.inst, 1u);
  EXPECT_EQ(second.geom, 0u);
  EXPECT_NEAR(second.u, 0.2f, 1e-5f);
  EXPECT_NEAR(second.v, 0.2f, 1e-5f);
}

TEST(SceneGltf, SingularNodeTransformIsNamed) {
  TempDir dir;
  const std::string nodes = R"([{"name": "flat", "mesh": 0, "scale": [1, 0, 1]}])";
  write_text(dir / "flat.gltf", gltf_with_nodes(nodes, "[0]"));
  expect_io_error([&] { load_scene_file(dir / "flat.gltf"); }, dir / "flat.gltf",
                  {"node \"flat\" (mesh 0): its world transform is singular"});
}

TEST(SceneGltf, ImportErrorsAreTheImportersOwn) {
  TempDir dir;
  write_text(dir / "bad.gltf", "{not json");
  expect_io_error([&] { load_scene_file(dir / "bad.gltf"); }, dir / "bad.gltf", {"glTF: not valid JSON"});
  expect_io_error([&] { load_scene_file(dir / "none.glb"); }, dir / "none.glb", {"no such file"});
}

TEST(SceneGltf, FlatFormatsGiveOneInstancePerMesh) {
  TempDir dir;
  write_obj(one_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), dir / "tri.obj");
  const SceneDescription scene = load_scene_file(dir / "tri.obj");
  ASSERT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.instances.size(), 1u);
  EXPECT_EQ(scene.instances[0].object_to_world.m, kIdentity);
}

// ---- building and tracing ----------------------------------------------------

// The description's instances with their transforms baked into the
// vertices, one mesh after another; first_triangle[i] is where instance i's
// triangles start.
TriangleMesh flatten(const SceneDescription& scene, std::vector<std::size_t>& first_triangle) {
  TriangleMesh flat;
  for (const SceneInstance& instance : scene.instances) {
    const TriangleMesh& mesh = scene.meshes[instance.mesh];
    first_triangle.push_back(flat.triangle_count());
    const auto base = static_cast<std::uint32_t>(flat.positions.size());
    const auto& m = instance.object_to_world.m;
    for (const Vec3f& p : mesh.positions)
      flat.positions.push_back({m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3], m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                                m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]});
    for (const auto& tri : mesh.indices) flat.indices.push_back({base + tri[0], base + tri[1], base + tri[2]});
  }
  return flat;
}

TEST(BuildScene, HitsAgreeWithNaiveOnTheFlattenedMesh) {
  TempDir dir;
  // Two copies of one soup, a third mesh nobody places, ids out of order.
  write_text(dir / "scene.json", R"({
    "meshes": [{"spec": "uniform:300:5"}, {"spec": "clustered:100"}],
    "instances": [{"mesh": 0, "id": 40}, {"mesh": 0, "id": 9, "transform": [0,0,1,1.5, 0,1,0,0, -1,0,0,1]}]})");
  const SceneDescription scene = load_scene_file(dir / "scene.json");
  std::vector<std::size_t> first;
  const TriangleMesh flat = flatten(scene, first);
  BuildOptions naive_options;
  naive_options.accel = "naive";
  const auto naive = make_accelerator(flat, naive_options);

  const BuiltScene built = build_scene(scene);
  EXPECT_EQ(built.mesh_scenes.size(), 2u);
  EXPECT_NE(built.mesh_scenes[0], nullptr);
  EXPECT_EQ(built.mesh_scenes[1], nullptr);  // no instance: not in the scene
  EXPECT_EQ(built.scene->stats().instances, 2u);
  EXPECT_EQ(built.scene->stats().instanced_triangles, 600u);

  gen::RayOptions options;
  options.width = options.height = 48;
  const std::vector<Ray> rays = gen::generate_rays(gen::RayKind::diffuse, built.trace_target(), options);
  std::vector<Hit> hits(rays.size()), naive_hits(rays.size());
  built.scene->intersect(rays, hits);
  built.to_file_hits(hits);
  naive->intersect(rays, naive_hits);
  std::size_t hit_count = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit& expected = naive_hits[i];
    const Hit& actual = hits[i];
    ASSERT_EQ(actual.is_hit(), expected.is_hit()) << "ray " << i;
    if (!expected.is_hit()) {
      EXPECT_EQ(actual.geom, kInvalidId);
      EXPECT_EQ(actual.inst, kInvalidId);
      continue;
    }
    ++hit_count;
    EXPECT_NEAR(actual.t, expected.t, 1e-4f * std::max(1.0f, expected.t)) << "ray " << i;
    const std::size_t instance = expected.prim >= first[1] ? 1 : 0;
    const std::uint32_t expected_id = instance == 0 ? 40u : 9u;
    const auto expected_prim = static_cast<std::uint32_t>(expected.prim - first[instance]);
    // Different triangles only in a tie.
    if (actual.inst == expected_id && actual.prim == expected_prim) {
      EXPECT_EQ(actual.geom, 0u);
      EXPECT_NEAR(actual.u, expected.u, 1e-3f);
      EXPECT_NEAR(actual.v, expected.v, 1e-3f);
    } else {
      EXPECT_FLOAT_EQ(actual.t, expected.t) << "ray " << i << ": another triangle, not at the same distance";
    }
  }
  EXPECT_GT(hit_count, rays.size() / 10);
}

TEST(BuildScene, MeshWithoutValidTrianglesIsLeftOut) {
  SceneDescription scene;
  scene.meshes.push_back(one_triangle({0, 0, 0}, {1, 1, 1}, {2, 2, 2}));  // degenerate
  scene.meshes.push_back(one_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  scene.instances.push_back({0, {}, 5, 0xFFFFFFFFu});
  scene.instances.push_back({1, {}, 6, 0xFFFFFFFFu});
  const BuiltScene built = build_scene(std::move(scene));
  EXPECT_EQ(built.mesh_scenes[0], nullptr);
  EXPECT_EQ(built.scene->stats().instances, 1u);
  const Hit hit = built.to_file_hit(built.scene->intersect(Ray{{0.2f, 0.2f, 1}, 0, {0, 0, -1}}));
  EXPECT_EQ(hit.inst, 6u);
  EXPECT_EQ(hit.geom, 1u);
  EXPECT_EQ(hit.prim, 0u);
}

TEST(BuildScene, MasksReachTheCore) {
  SceneDescription scene;
  scene.meshes.push_back(one_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  scene.instances.push_back({0, {}, 1, 0x2u});
  const BuiltScene built = build_scene(std::move(scene));
  const Ray ray{{0.2f, 0.2f, 1}, 0, {0, 0, -1}};
  EXPECT_TRUE(built.scene->intersect(ray, 0x2u).is_hit());
  EXPECT_FALSE(built.scene->intersect(ray, 0x1u).is_hit());
}

TEST(BuildScene, BadDescriptionIsASceneError) {
  SceneDescription scene;
  scene.meshes.push_back(one_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  scene.instances.push_back({3, {}, 0, 0xFFFFFFFFu});
  EXPECT_THROW(build_scene(scene), SceneError);
  scene.instances[0].mesh = 0;
  scene.instances[0].object_to_world.m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0};
  try {
    build_scene(scene);
    ADD_FAILURE() << "no SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("instance 0 (of mesh 0)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rtaccel::io::test
