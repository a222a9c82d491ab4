// Mesh import must turn every broken input into an IoError naming the file:
// never a crash, a hang or an allocation the size a header claims. (Under
// AddressSanitizer such an allocation aborts the test.)
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>

#include "io_test_support.hpp"
#include "rtaccel/io/mesh_import.hpp"

namespace rtaccel::io::test {
namespace {

class MalformedMesh : public ::testing::Test {
 protected:
  fs::path write(const std::string& name, const std::string& bytes) {
    const fs::path file = dir_ / name;
    write_bytes(file, bytes);
    return file;
  }
  void expect_rejected(const std::string& name, const std::string& bytes, std::initializer_list<std::string_view> words) {
    const fs::path file = write(name, bytes);
    expect_io_error([&] { import_mesh(file); }, file, words);
  }
  TempDir dir_;
};

std::string garbage(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng());
  return s;
}

const char* kPlyTriangleHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

std::string binary_ply_header(const std::string& vertex_count, const std::string& face_count,
                              const std::string& list = "uchar int") {
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + vertex_count +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + face_count + "\nproperty list " +
         list + " vertex_indices\nend_header\n";
}

std::string binary_triangle_body() {
  std::string s;
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put_f32(s, f);
  put_u8(s, 3);
  for (std::uint32_t i : {0u, 1u, 2u}) put_u32(s, i);
  return s;
}

// --- the file itself -----------------------------------------------------------

TEST_F(MalformedMesh, MissingFile) {
  const fs::path file = dir_ / "missing.obj";
  expect_io_error([&] { import_mesh(file); }, file, {"no such file"});
}

TEST_F(MalformedMesh, Directory) {
  fs::create_directory(dir_ / "folder.obj");
  expect_io_error([&] { import_mesh(dir_ / "folder.obj"); }, dir_ / "folder.obj", {"directory"});
}

TEST_F(MalformedMesh, Fifo) {
  const fs::path fifo = dir_ / "pipe.ply";
  if (::mkfifo(fifo.c_str(), 0600) != 0) GTEST_SKIP() << "mkfifo not available";
  expect_io_error([&] { import_mesh(fifo); }, fifo, {"not a regular file"});
}

TEST_F(MalformedMesh, Unreadable) {
  const fs::path file = write("secret.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  fs::permissions(file, fs::perms::none);
  if (std::ifstream(file).is_open()) GTEST_SKIP() << "running with permission to read any file (root?)";
  expect_io_error([&] { import_mesh(file); }, file, {"cannot open"});
}

TEST_F(MalformedMesh, EmptyFiles) {
  for (const char* name : {"empty.obj", "empty.ply", "empty.off", "empty.stl", "empty.gltf"})
    expect_rejected(name, "", {"empty"});
}

TEST_F(MalformedMesh, UnknownOrMissingExtension) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  expect_rejected("mesh.xyz123", obj, {"unsupported file extension", ".xyz123"});
  expect_rejected("mesh", obj, {"no file extension"});
  expect_rejected("mesh.", obj, {"no file extension"});
}

// --- garbage -----------------------------------------------------------------

TEST_F(MalformedMesh, GarbageBytes) {
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    const std::string bytes = garbage(3000, seed);
    for (const char* ext : {".obj", ".ply", ".off", ".stl", ".gltf", ".glb"}) {
      const fs::path file = write("garbage" + std::to_string(seed) + ext, bytes);
      expect_io_error([&] { import_mesh(file); }, file, {});
    }
  }
}

TEST_F(MalformedMesh, TextThatIsNoMesh) {
  expect_rejected("words.obj", "hello\nthis is not a mesh\n", {"no meshes"});
  expect_rejected("words.ply", "hello\n", {"not a PLY file"});
  expect_rejected("words.off", "hello\n", {"not an OFF file"});
  expect_rejected("words.stl", "hello world, not an STL file at all\n", {"Assimp"});
}

TEST_F(MalformedMesh, PlyOrOffContentBehindAnAmbiguousExtension) {
  // .gltf, .glb and .xml have several readers: Assimp would sniff the
  // content and could reach its PLY or OFF reader without the guards.
  expect_rejected("sneaky.gltf", binary_ply_header("4000000000", "1") + binary_triangle_body(), {"looks like PLY"});
  expect_rejected("sneaky.xml", "OFF\n4000000000 1 0\n0 0 0\n", {"looks like OFF"});
}

// --- OBJ ---------------------------------------------------------------------

TEST_F(MalformedMesh, ObjFaceIndexOutOfRange) {
  expect_rejected("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", {"out of range"});
  expect_rejected("negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n", {"out of range"});
  expect_rejected("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", {"Invalid face index"});
}

TEST_F(MalformedMesh, ObjMaterialLibraryThatIsAFifoDoesNotHang) {
  const fs::path fifo = dir_ / "lib.mtl";
  if (::mkfifo(fifo.c_str(), 0600) != 0) GTEST_SKIP() << "mkfifo not available";
  // Should the importer open the FIFO, it would block; a watchdog then opens
  // the other end so the test fails instead of hanging.
  std::atomic<bool> watchdog_fired{false};
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::thread watchdog([&] {
    std::unique_lock<std::mutex> lock(m);
    if (cv.wait_for(lock, std::chrono::seconds(10), [&] { return done; })) return;
    watchdog_fired = true;
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  });
  const fs::path file = write("with_mtl.obj", "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n");
  TriangleMesh mesh;
  EXPECT_NO_THROW(mesh = import_mesh(file));
  {
    std::lock_guard<std::mutex> lock(m);
    done = true;
  }
  cv.notify_all();
  watchdog.join();
  EXPECT_FALSE(watchdog_fired) << "the importer opened a FIFO";
  EXPECT_EQ(mesh.triangle_count(), 1u);
}

// --- PLY ---------------------------------------------------------------------

TEST_F(MalformedMesh, PlyHugeVertexCountInATinyFile) {
  // Assimp 5.2 would allocate 4e9 vertices before reading any of them.
  expect_rejected("huge.ply", binary_ply_header("4000000000", "1") + binary_triangle_body(),
                  {"truncated", "vertex"});
  std::string ascii = kPlyTriangleHeader;
  ascii.replace(ascii.find("vertex 3"), 8, "vertex 4000000000");
  expect_rejected("huge_ascii.ply", ascii + "0 0 0\n1 0 0\n0 1 0\n", {"truncated", "4000000000 \"vertex\""});
  std::string faces = kPlyTriangleHeader;
  faces.replace(faces.find("face 1"), 6, "face 4294967295");
  expect_rejected("huge_faces.ply", faces + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"truncated", "face"});
}

TEST_F(MalformedMesh, PlyCountsBeyond32Bits) {
  expect_rejected("count64.ply", binary_ply_header("4294967296", "1") + binary_triangle_body(), {"element count"});
  expect_rejected("countneg.ply", binary_ply_header("-3", "1") + binary_triangle_body(), {"element count"});
}

TEST_F(MalformedMesh, PlyHugeListLength) {
  // A face claiming 0xF0000000 indices: Assimp would allocate them first.
  std::string s = binary_ply_header("3", "1", "uint int");
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put_f32(s, f);
  put_u32(s, 0xF0000000u);
  put_u32(s, 0);
  expect_rejected("hugelist.ply", s, {"truncated", "face"});

  std::string neg = binary_ply_header("3", "1", "int int");
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put_f32(neg, f);
  put_u32(neg, 0xFFFFFFFFu);  // -1
  expect_rejected("neglist.ply", neg, {"negative length"});

  expect_rejected("hugelist_ascii.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n",
                  {"claims 4000000000 values"});
  expect_rejected("neglist_ascii.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\n-1 0 1 2\n",
                  {"list length"});
}

TEST_F(MalformedMesh, PlyTruncatedBinary) {
  const std::string full = binary_ply_header("3", "1") + binary_triangle_body();
  for (std::size_t cut : {1u, 5u, 13u, 20u}) {
    const std::string name = "cut" + std::to_string(cut) + ".ply";
    expect_rejected(name, full.substr(0, full.size() - cut), {"truncated binary PLY"});
  }
  expect_rejected("headeronly.ply", binary_ply_header("3", "1"), {"truncated binary PLY", "vertex"});
  expect_rejected("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", {"no end_header"});
}

TEST_F(MalformedMesh, PlyTruncatedAscii) {
  expect_rejected("cut.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0\n", {"truncated PLY", "vertex"});
  expect_rejected("short_line.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
                  {"too few values"});
  expect_rejected("short_list.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
                  {"claims 3 values"});
}

TEST_F(MalformedMesh, PlyFaceIndexOutOfRange) {
  expect_rejected("range.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", {"out of range"});
  std::string s = binary_ply_header("3", "1");
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put_f32(s, f);
  put_u8(s, 3);
  for (std::uint32_t i : {0u, 1u, 0xFFFFFFFFu}) put_u32(s, i);
  expect_rejected("range_binary.ply", s, {"out of range"});
}

TEST_F(MalformedMesh, PlyInputsAssimpWouldMisread) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  // Blank lines: Assimp 5.2 reads them as entries full of zeros.
  expect_rejected("blank_body.ply", std::string(kPlyTriangleHeader) + "0 0 0\n\n1 0 0\n0 1 0\n3 0 1 2\n",
                  {"blank line"});
  // Integers Assimp would wrap or cut short.
  expect_rejected("wrap.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 4294967298\n",
                  {"32-bit integer"});
  expect_rejected("frac.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 1.5\n",
                  {"32-bit integer"});
  expect_rejected("extra.ply", std::string(kPlyTriangleHeader) + "0 0 0 9\n1 0 0\n0 1 0\n3 0 1 2\n", {"4 values"});
  expect_rejected("nul.ply", std::string(kPlyTriangleHeader) + "0 0 0\n1 0 0" + std::string(1, '\0') + "\n0 1 0\n3 0 1 2\n",
                  {"NUL"});
  expect_rejected("cr.ply", std::string(kPlyTriangleHeader) + "0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r", {"carriage return"});
}

TEST_F(MalformedMesh, PlyStructuresAssimpCannotHandle) {
  const std::string vertex = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_rejected("two_vertex.ply", "ply\nformat ascii 1.0\n" + vertex + vertex + face + "end_header\n" + body,
                  {"second \"vertex\" element"});
  expect_rejected("two_face.ply", "ply\nformat ascii 1.0\n" + vertex + face + face + "end_header\n" + body + "3 0 1 2\n",
                  {"second \"face\" element"});
  expect_rejected("strips.ply",
                  "ply\nformat ascii 1.0\n" + vertex + "element tristrips 1\nproperty list int int vertex_indices\n" +
                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                  {"tristrips"});
  expect_rejected("empty_element.ply", "ply\nformat ascii 1.0\n" + vertex + face + "element junk 1000000\n" +
                                           "end_header\n" + body,
                  {"no properties"});
  expect_rejected("bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float128 x\n" + face +
                                      "end_header\n" + body,
                  {"unknown property type"});
  expect_rejected("float_count.ply", "ply\nformat ascii 1.0\n" + vertex +
                                         "element face 1\nproperty list float int vertex_indices\nend_header\n" + body,
                  {"not an integer type"});
  expect_rejected("bad_format.ply", "ply\nformat binary_middle_endian 1.0\n" + vertex + face + "end_header\n" + body,
                  {"unknown format"});
  // Assimp indexes a face's vertex list with its texture coordinates.
  expect_rejected("texcoord.ply",
                  "ply\nformat ascii 1.0\n" + vertex +
                      "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 8 0 0 1 0 0 1 1 1\n",
                  {"8 texture coordinates", "3 vertex indices"});
  expect_rejected("texcoord_only.ply",
                  "ply\nformat ascii 1.0\n" + vertex +
                      "element face 1\nproperty uchar n\nproperty list uchar float texcoord\n"
                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 6 0 0 1 0 0 1\n",
                  {"6 texture coordinates", "0 vertex indices"});
}

// --- OFF ---------------------------------------------------------------------

TEST_F(MalformedMesh, OffHugeCounts) {
  expect_rejected("huge.off", "OFF\n4000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"truncated OFF", "4000000000"});
  expect_rejected("huge_faces.off", "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"truncated OFF"});
  expect_rejected("wrap.off", "OFF\n4294967299 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"32 bits"});
}

TEST_F(MalformedMesh, OffTruncated) {
  expect_rejected("cut.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"truncated OFF", "2 faces"});
  expect_rejected("cut_vertices.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n", {"truncated OFF", "3 vertices"});
}

TEST_F(MalformedMesh, OffFacesAssimpWouldAlterSilently) {
  // Assimp 5.2 clamps this index to the last vertex.
  expect_rejected("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", {"vertex index 7", "3 vertices"});
  // ... and drops faces of more than 9 vertices.
  std::string ten = "OFF\n10 1 0\n";
  for (int i = 0; i < 10; ++i) ten += std::to_string(i) + " " + std::to_string(i * i) + " 0\n";
  ten += "10 0 1 2 3 4 5 6 7 8 9\n";
  expect_rejected("ten.off", ten, {"10 vertices", "more than 9"});
  expect_rejected("zero.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n0\n", {"no vertices"});
  expect_rejected("short_face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", {"lists only 2"});
  expect_rejected("neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -2\n", {"lists only 2"});
  // Without an edge count Assimp takes the first coordinate for it.
  expect_rejected("no_edges.off", "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"edge count"});
}

TEST_F(MalformedMesh, OffLineTooLongForAssimp) {
  std::string s = "OFF\n3 1 0\n0 0 0" + std::string(5000, ' ') + "\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_rejected("long.off", s, {"longer than 4095"});
}

TEST_F(MalformedMesh, OffWithoutHeaderAndAVertexCountStartingWith4) {
  // Assimp 5.2 reads "4" as the prefix of "4OFF" and the rest as the counts.
  expect_rejected("four.off", "4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", {"starts with 4"});
}

TEST_F(MalformedMesh, OffNulByte) {
  expect_rejected("nul.off", std::string("OFF\n3 1 0\n0 0 0\n1 0 0\0\n0 1 0\n3 0 1 2\n", 37), {"NUL"});
}

// --- STL and glTF --------------------------------------------------------------

TEST_F(MalformedMesh, StlBinaryCountBeyondTheFile) {
  std::string s(80, ' ');
  put_u32(s, 4000000000u);
  s += std::string(50, '\0');
  expect_rejected("huge.stl", s, {"Assimp"});
}

TEST_F(MalformedMesh, GltfBrokenBuffers) {
  expect_rejected("no_json.gltf", "{ \"asset\": ", {"not valid JSON"});
  const std::string huge_accessor =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)"
      R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":4000000000,"type":"VEC3"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  expect_rejected("huge_accessor.gltf", huge_accessor, {"Assimp"});
  const std::string missing_bin =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"nowhere.bin"}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  expect_rejected("missing_bin.gltf", missing_bin, {"Assimp"});
}

std::string gltf_with_primitive(const std::string& primitive, const std::string& version = "2.0") {
  // Three positions (0,0,0) (1,0,0) (0,1,0) and indices 0 1 2 as uint16.
  return R"({"asset":{"version":")" + version +
         R"("},"buffers":[{"byteLength":42,"uri":"data:application/octet-stream;base64,)"
         R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA"}],)"
         R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
         R"({"bufferView":1,"componentType":5123,"count":1,"type":"SCALAR"},)"
         R"({"bufferView":0,"componentType":5126,"count":2,"type":"VEC3","min":[0,0,0],"max":[1,0,0]}],)"
         R"("meshes":[{"primitives":[)" + primitive + R"(]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
}

TEST_F(MalformedMesh, GltfStripsAndFansTooShortForAssimp) {
  // Assimp 5.2 computes count - 2 (or - 1) faces without checking count.
  expect_rejected("strip1.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":0},"indices":1,"mode":5})"),
                  {"triangle strip or fan", "1 vertices"});
  expect_rejected("fan2.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":2},"mode":6})"),
                  {"triangle strip or fan", "2 vertices"});
  expect_rejected("linestrip1.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":0},"indices":1,"mode":3})"),
                  {"line strip or loop", "1 vertices"});
  expect_rejected("loop1.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":0},"indices":1,"mode":2})"),
                  {"line strip or loop"});
  // The smallest valid ones are fine.
  const fs::path ok = write("strip3.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":0},"mode":5})"));
  EXPECT_EQ(import_mesh(ok).triangle_count(), 1u);
}

TEST_F(MalformedMesh, Gltf1IsRejected) {
  // Assimp 5.2's glTF 1.0 reader reads accessors past their buffer views
  // (Debian's build then aborts on an assertion) and crashes on strips.
  const std::string v1 =
      R"({"asset":{"version":"1.0"},"accessors":{"pos":{"count":4}},)"
      R"("meshes":{"m":{"primitives":[{"attributes":{"POSITION":"pos"},"mode":5}]}}})";
  expect_rejected("v1.gltf", v1, {"glTF 1.0 is not supported"});
  // A string scene id makes Assimp load the scene with its 1.0 reader, whatever the version.
  expect_rejected("scene_id.gltf", R"({"asset":{"version":"2.0"},"scene":"s","scenes":{"s":{"nodes":[]}}})",
                  {"glTF 1.0 is not supported"});
  expect_rejected("number.gltf", R"({"asset":{"version":1.0}})", {"glTF 1.0 is not supported"});
}

TEST_F(MalformedMesh, GltfDuplicateKeysAndBadModes) {
  // Assimp's JSON reader takes the first of two equal keys, nlohmann's the
  // last: such files are refused rather than checked one way and read another.
  expect_rejected("dup.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":0},"mode":5,"mode":4})"),
                  {"same key twice"});
  expect_rejected("mode.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":0},"mode":5.5})"), {"mode"});
  expect_rejected("mode7.gltf", gltf_with_primitive(R"({"attributes":{"POSITION":0},"mode":7})"), {"mode"});
  // No POSITION: Assimp takes 0 vertices for a non-indexed strip.
  expect_rejected("nopos.gltf", gltf_with_primitive(R"({"attributes":{},"mode":6})"), {"0 vertices"});
}

TEST_F(MalformedMesh, GltfDeepNesting) {
  // Assimp's JSON parser recurses once per level and overflows the stack.
  expect_rejected("deep.gltf", R"({"asset":{"version":"2.0"},"extras":)" + std::string(100000, '[') , {"nested"});
  std::string strings = R"({"asset":{"version":"2.0"},"extras":")" + std::string(100000, '[') + R"("})";
  expect_rejected("brackets_in_a_string.gltf", strings, {"Assimp cannot read it"});  // passes the guard
}

std::string glb(const std::string& json, const std::string& bin) {
  std::string padded_json = json;
  while (padded_json.size() % 4 != 0) padded_json += ' ';
  std::string s = "glTF";
  put_u32(s, 2);
  put_u32(s, static_cast<std::uint32_t>(12 + 8 + padded_json.size() + 8 + bin.size()));
  put_u32(s, static_cast<std::uint32_t>(padded_json.size()));
  put_u32(s, 0x4E4F534Au);  // "JSON"
  s += padded_json;
  put_u32(s, static_cast<std::uint32_t>(bin.size()));
  put_u32(s, 0x004E4942u);  // "BIN\0"
  s += bin;
  return s;
}

TEST_F(MalformedMesh, GlbContainer) {
  std::string bin;
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put_f32(bin, f);
  const std::string json =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  const std::string good = glb(json, bin);
  const fs::path file = write("good.glb", good);
  const TriangleMesh mesh = import_mesh(file);
  EXPECT_EQ(corners(mesh), (std::vector<Corners>{{Vec3f{0, 0, 0}, Vec3f{1, 0, 0}, Vec3f{0, 1, 0}}}));

  expect_rejected("short.glb", good.substr(0, 16), {"truncated binary glTF"});
  std::string lying = good;
  lying[12] = '\x7f';  // JSON chunk longer than the file
  expect_rejected("lying.glb", lying, {"binary glTF"});
  std::string strip = glb(R"({"asset":{"version":"2.0"},"accessors":[{"count":1}],)"
                          R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":6}]}]})",
                          bin);
  expect_rejected("strip.glb", strip, {"triangle strip or fan"});
}

}  // namespace
}  // namespace rtaccel::io::test
