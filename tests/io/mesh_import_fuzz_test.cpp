// Mutation fuzzing of import_mesh: small valid files in each tested format,
// mutated at random (fixed seeds), must import or throw IoError, nothing
// else. Run under the sanitizers this also checks the guards' own code. Set
// RTACCEL_FUZZ_ITERATIONS for a longer run.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "io_test_support.hpp"
#include "rtaccel/io/mesh_import.hpp"

// Assimp 5.2's OBJ and STL readers leak what they had built when they give up
// on a malformed file; those leaks are Assimp's, not the wrapper's. (Read by
// LeakSanitizer in sanitizer builds, unused otherwise.)
extern "C" const char* __lsan_default_suppressions() { return "leak:libassimp.so\n"; }

namespace rtaccel::io::test {
namespace {

int iterations() {
  if (const char* env = std::getenv("RTACCEL_FUZZ_ITERATIONS")) return std::max(1, std::atoi(env));
  return 150;
}

// numbers_only: edit only digit runs, so structured text (JSON) stays
// well-formed and the counts, offsets, indices and modes get explored.
std::string mutate(const std::string& input, std::mt19937& rng, bool numbers_only) {
  std::string s = input;
  auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng() % n); };
  const int edits = 1 + static_cast<int>(rng() % 3);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    switch (numbers_only ? 3 : rng() % 7) {
      case 0:  // overwrite a byte
        s[pick(s.size())] = static_cast<char>(rng());
        break;
      case 1:  // overwrite a byte with something structural
        s[pick(s.size())] = " \n\r\t0123456789-.#e"[rng() % 18];
        break;
      case 2:  // truncate
        s.resize(pick(s.size()));
        break;
      case 3: {  // replace a digit run by a big or odd number
        const std::size_t at = s.find_first_of("0123456789", pick(s.size()));
        if (at == std::string::npos) break;
        const std::size_t stop = s.find_first_not_of("0123456789", at);
        static const char* const numbers[] = {"4294967295", "4294967296", "2147483648", "99999999999999999999",
                                              "0", "1", "2", "3", "5", "6", "10", "255", "65536", "-1", "1e38",
                                              "nan"};
        s.replace(at, (stop == std::string::npos ? s.size() : stop) - at, numbers[rng() % 16]);
        break;
      }
      case 4: {  // duplicate a line
        const std::size_t at = s.rfind('\n', pick(s.size()));
        const std::size_t begin = at == std::string::npos ? 0 : at + 1;
        const std::size_t end = s.find('\n', begin);
        const std::string line = s.substr(begin, end == std::string::npos ? std::string::npos : end - begin + 1);
        s.insert(begin, line);
        break;
      }
      case 5: {  // delete a line
        const std::size_t at = s.rfind('\n', pick(s.size()));
        const std::size_t begin = at == std::string::npos ? 0 : at + 1;
        const std::size_t end = s.find('\n', begin);
        s.erase(begin, end == std::string::npos ? std::string::npos : end - begin + 1);
        break;
      }
      default: {  // insert random bytes
        std::string junk(1 + rng() % 8, '\0');
        for (char& c : junk) c = static_cast<char>(rng());
        s.insert(pick(s.size() + 1), junk);
        break;
      }
    }
  }
  return s;
}

void fuzz(const std::string& name, const std::string& seed_file, std::uint32_t seed, bool numbers_only = false) {
  TempDir dir;
  std::mt19937 rng(seed);
  int imported = 0, rejected = 0;
  for (int i = 0; i < iterations(); ++i) {
    const std::string bytes = mutate(seed_file, rng, numbers_only);
    const fs::path file = dir / name;
    write_bytes(file, bytes);
    try {
      const TriangleMesh mesh = import_mesh(file);
      for (const auto& tri : mesh.indices)
        for (std::uint32_t v : tri) ASSERT_LT(v, mesh.positions.size()) << "iteration " << i;
      ++imported;
    } catch (const IoError& e) {
      EXPECT_EQ(e.file(), file);
      ++rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "iteration " << i << ": not an IoError: " << e.what();
    }
  }
  EXPECT_EQ(imported + rejected, iterations());
}

const char* kObj =
    "# cube corner\nmtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvt 0 0\n"
    "o one\nusemtl a\nf 1/1/1 2/1/1 3/1/1 4/1/1\ng two\nf 1 2 5\nl 1 5\np 3\nf -1 -2 -3\n";

const char* kPlyAscii =
    "ply\nformat ascii 1.0\ncomment x\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
    "property uchar red\nelement face 3\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
    "end_header\n0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n0 0 1 5\n4 0 1 2 3 8 0 0 1 0 1 1 0 1\n3 0 1 4 0\n3 4 3 2 6 0 0 1 0 0 1\n";

const char* kOff = "OFF\n# comment\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n4 0 1 2 3\n3 0 1 4 1 0 0\n3 4 3 2\n";

const char* kStl =
    "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
    "facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n";

std::string binary_ply() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nelement extra 2\nproperty list ushort short values\n"
      "end_header\n";
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f}) put_f32(s, f);
  put_u8(s, 3);
  for (std::uint32_t i : {0u, 1u, 2u}) put_u32(s, i);
  put_u8(s, 4);
  for (std::uint32_t i : {0u, 1u, 2u, 3u}) put_u32(s, i);
  for (int e = 0; e < 2; ++e) {
    put_u16(s, 2);
    put_u16(s, 7);
    put_u16(s, 9);
  }
  return s;
}

std::string binary_stl() {
  std::string s(80, 'x');
  put_u32(s, 2);
  for (int t = 0; t < 2; ++t) {
    for (float f : {0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put_f32(s, f + static_cast<float>(t));
    put_u16(s, 0);
  }
  return s;
}

const char* kGltf =
    R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":60,"uri":"data:application/octet-stream;base64,)"
    R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAACAPwAAgD8AAAAAAAAAAAAAgD8AAAAAAAABAAIAAAACAAMA"}],)"
    R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}],)"
    R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
    R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}],)"
    R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1},{"attributes":{"POSITION":0},"mode":5}]}],)"
    R"("nodes":[{"mesh":0,"children":[1]},{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";

const char* kGltf1 =
    R"({"asset":{"version":"1.0"},"buffers":{"b":{"byteLength":42,"type":"arraybuffer","uri":)"
    R"("data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA"}},)"
    R"("bufferViews":{"bv0":{"buffer":"b","byteOffset":0,"byteLength":36,"target":34962},)"
    R"("bv1":{"buffer":"b","byteOffset":36,"byteLength":6,"target":34963}},)"
    R"("accessors":{"pos":{"bufferView":"bv0","byteOffset":0,"componentType":5126,"count":3,"type":"VEC3"},)"
    R"("idx":{"bufferView":"bv1","byteOffset":0,"componentType":5123,"count":3,"type":"SCALAR"}},)"
    R"("meshes":{"m":{"primitives":[{"attributes":{"POSITION":"pos"},"indices":"idx","mode":4}]}},)"
    R"("nodes":{"n":{"meshes":["m"]}},"scenes":{"s":{"nodes":["n"]}},"scene":"s"})";

TEST(FuzzImport, Obj) { fuzz("f.obj", kObj, 1); }
TEST(FuzzImport, PlyAscii) { fuzz("f.ply", kPlyAscii, 2); }
TEST(FuzzImport, PlyBinary) { fuzz("f.ply", binary_ply(), 3); }
TEST(FuzzImport, Off) { fuzz("f.off", kOff, 4); }
TEST(FuzzImport, StlAscii) { fuzz("f.stl", kStl, 5); }
TEST(FuzzImport, StlBinary) { fuzz("f.stl", binary_stl(), 6); }
TEST(FuzzImport, Gltf) { fuzz("f.gltf", kGltf, 7); }
TEST(FuzzImport, GltfNumbers) { fuzz("f.gltf", kGltf, 9, true); }
TEST(FuzzImport, Gltf1) { fuzz("f.gltf", kGltf1, 8); }  // mostly rejected as glTF 1.0; mutations may make it 2.0
TEST(FuzzImport, PlyAsciiNumbers) { fuzz("f.ply", kPlyAscii, 10, true); }
TEST(FuzzImport, OffNumbers) { fuzz("f.off", kOff, 11, true); }
TEST(FuzzImport, ObjNumbers) { fuzz("f.obj", kObj, 12, true); }

}  // namespace
}  // namespace rtaccel::io::test
