// Mesh import through Assimp: each format's triangles, corner by corner and
// in the documented order (docs/mesh-import.md), and write_obj round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "io_test_support.hpp"
#include "rtaccel/io/mesh_import.hpp"

namespace rtaccel::io::test {
namespace {

using Polygons = std::vector<std::vector<Vec3f>>;

const Vec3f A{0, 0, 0}, B{1, 0, 0}, C{1, 1, 0}, D{0, 1, 0}, E{0.5f, 1.5f, 0}, F{2, 0, 1}, G{2, 1, 1};

// One scratch directory for the whole test binary, removed at exit.
const TempDir& scratch() {
  static const TempDir dir;
  return dir;
}

TriangleMesh import_text(const std::string& name, const std::string& text) {
  const fs::path file = scratch() / name;
  write_bytes(file, text);
  return import_mesh(file);
}

// --- OBJ ---------------------------------------------------------------------

const char* kObjVertices =
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n"
    "v 0.5 1.5 0\n"
    "v 2 0 1\n"
    "v 2 1 1\n";

TEST(ImportObj, Triangles) {
  const TriangleMesh mesh = import_text("tris.obj", std::string(kObjVertices) + "f 1 2 3\nf 3 4 1\nf 6 7 2\n");
  EXPECT_TRIANGLES(mesh, fans({{A, B, C}, {C, D, A}, {F, G, B}}));
}

TEST(ImportObj, QuadIsFanTriangulatedFromItsFirstVertex) {
  const TriangleMesh mesh = import_text("quad.obj", std::string(kObjVertices) + "f 1 2 3 4\n");
  EXPECT_TRIANGLES(mesh, (std::vector<Corners>{{A, B, C}, {A, C, D}}));
}

TEST(ImportObj, Pentagon) {
  const TriangleMesh mesh = import_text("penta.obj", std::string(kObjVertices) + "f 1 2 3 5 4\n");
  EXPECT_TRIANGLES(mesh, (std::vector<Corners>{{A, B, C}, {A, C, E}, {A, E, D}}));
}

TEST(ImportObj, MixedFacesLinesAndPointsKeepFileOrder) {
  const TriangleMesh mesh = import_text(
      "mixed.obj", std::string(kObjVertices) +
                       "f 2 3 4 1\n"
                       "l 1 2 3\n"
                       "f 6 7 2\n"
                       "p 5\n"
                       "f 1 2 3 5 4\n"
                       "f 7 6 1\n");
  EXPECT_TRIANGLES(mesh, fans({{B, C, D, A}, {F, G, B}, {A, B, C, E, D}, {G, F, A}}));
}

TEST(ImportObj, VerticesAreNeverWeldedOrReordered) {
  // Assimp's OBJ reader gives every face corner its own vertex.
  const TriangleMesh mesh = import_text("corners.obj", std::string(kObjVertices) + "f 1 2 3 4\nf 2 6 7 3\n");
  ASSERT_EQ(mesh.positions.size(), 8u);
  EXPECT_EQ(mesh.positions, (std::vector<Vec3f>{A, B, C, D, B, F, G, C}));
  EXPECT_EQ(mesh.indices, (std::vector<std::array<std::uint32_t, 3>>{{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}}));
}

TEST(ImportObj, NegativeIndicesCountFromTheLastVertex) {
  const TriangleMesh mesh = import_text("neg.obj", std::string(kObjVertices) + "f -3 -2 -1\n");
  EXPECT_TRIANGLES(mesh, fans({{E, F, G}}));
}

TEST(ImportObj, CrLfAndNoFinalNewline) {
  const TriangleMesh mesh = import_text("crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\nf 1 2 3 4");
  EXPECT_TRIANGLES(mesh, fans({{A, B, C, D}}));
}

TEST(ImportObj, ObjectsGroupsAndMaterialsInFileOrder) {
  const TriangleMesh mesh = import_text("objects.obj", std::string("mtllib missing.mtl\n") + kObjVertices +
                                                           "o first\n"
                                                           "usemtl red\n"
                                                           "f 1 2 3\n"
                                                           "usemtl blue\n"
                                                           "f 1 3 4\n"
                                                           "usemtl red\n"
                                                           "f 2 6 7\n"
                                                           "o second\n"
                                                           "f 3 4 5\n"
                                                           "g group\n"
                                                           "f 4 5 1\n");
  EXPECT_TRIANGLES(mesh, fans({{A, B, C}, {A, C, D}, {B, F, G}, {C, D, E}, {D, E, A}}));
}

TEST(ImportObj, ReopenedObjectMovesItsFacesForward) {
  // Documented Assimp 5.2 behaviour: faces are grouped per object, in the
  // order objects first appear, so "o a ... o b ... o a" moves the second
  // part of a before b.
  const TriangleMesh mesh = import_text("reopen.obj", std::string(kObjVertices) +
                                                          "o a\nusemtl m1\nf 1 2 3\n"
                                                          "o b\nusemtl m2\nf 4 5 1\n"
                                                          "o a\nusemtl m1\nf 6 7 2\n");
  EXPECT_TRIANGLES(mesh, fans({{A, B, C}, {F, G, B}, {D, E, A}}));
}

TEST(ImportObj, UppercaseExtension) {
  const TriangleMesh mesh = import_text("UPPER.OBJ", std::string(kObjVertices) + "f 1 2 3\n");
  EXPECT_TRIANGLES(mesh, fans({{A, B, C}}));
}

TEST(ImportObj, FilesWithoutTrianglesGiveAnEmptyMesh) {
  // Points and lines only: a mesh, but no triangles.
  TriangleMesh mesh = import_text("points.obj", std::string(kObjVertices) + "p 1 2\nl 2 3\n");
  EXPECT_EQ(mesh.triangle_count(), 0u);
  mesh = import_text("cloud.obj", kObjVertices);
  EXPECT_EQ(mesh.triangle_count(), 0u);
  // Nothing but comments and grouping statements: deliberately empty.
  mesh = import_text("comments.obj", "# nothing here\r\n\n  # still nothing\no empty\ng none\n");
  EXPECT_EQ(mesh.triangle_count(), 0u);
  EXPECT_TRUE(mesh.positions.empty());
}

// --- PLY ---------------------------------------------------------------------

const char* kPlyAsciiHeader =
    "ply\n"
    "format ascii 1.0\n"
    "comment made by hand\n"
    "element vertex 7\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "element face 4\n"
    "property list uchar int vertex_indices\n"
    "end_header\n";

const char* kPlyAsciiBody =
    "0 0 0\n"
    "1 0 0\n"
    "1 1 0\n"
    "0 1 0\n"
    "0.5 1.5 0\n"
    "2 0 1\n"
    "2 1 1\n"
    "3 0 1 2\n"
    "4 0 1 2 3\n"
    "5 0 1 2 4 3\n"
    "3 5 6 1\n";

Polygons ply_polygons() { return {{A, B, C}, {A, B, C, D}, {A, B, C, E, D}, {F, G, B}}; }

TEST(ImportPly, Ascii) {
  const TriangleMesh mesh = import_text("a.ply", std::string(kPlyAsciiHeader) + kPlyAsciiBody);
  EXPECT_TRIANGLES(mesh, fans(ply_polygons()));
  // PLY vertices are shared and come through in file order.
  EXPECT_EQ(mesh.positions, (std::vector<Vec3f>{A, B, C, D, E, F, G}));
}

TEST(ImportPly, AsciiWithCrLfAndNoFinalNewline) {
  std::string text = std::string(kPlyAsciiHeader) + kPlyAsciiBody;
  text.pop_back();  // Assimp 5.2 misreads a last line without a newline: the guard adds one
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_TRIANGLES(import_text("nonl.ply", text), fans(ply_polygons()));
  EXPECT_TRIANGLES(import_text("crlf.ply", crlf), fans(ply_polygons()));
}

TEST(ImportPly, AsciiLastLineWithoutNewlineAfterLongerLines) {
  // The case that shows Assimp's stale line buffer: longer earlier lines.
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0.000000000 0.000000000 0.000000000\n1.000000000 0.000000000 0.000000000\n"
      "0.000000000 1.000000000 0.000000000\n3 0 1 2";
  EXPECT_TRIANGLES(import_text("stale.ply", text), fans({{A, B, D}}));
}

TEST(ImportPly, CommentsAndExtraElementsAreSkipped) {
  const std::string text =
      "ply\nformat ascii 1.0\ncomment TextureFile tex.png\nobj_info generated\n"
      "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "comment between elements\n"
      "element face 1\nproperty uchar flags\nproperty list uchar uint vertex_indices\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
      "end_header\n"
      "0 0 0 255\n1 0 0 255\n1 1 0 255\n0 1 0 255\n"
      "7 4 0 1 2 3\n"
      "0 1\n";
  EXPECT_TRIANGLES(import_text("extras.ply", text), fans({{A, B, C, D}}));
}

TEST(ImportPly, HeaderLayoutsAssimpWouldMisread) {
  // The guard hands Assimp a clean header, so these read as intended.
  const std::string vertex = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const auto expected = fans({{A, B, D}});
  // A comment or a blank line between an element's properties (Assimp would
  // drop the properties after it).
  EXPECT_TRIANGLES(import_text("comment_in_element.ply",
                               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\ncomment c\nproperty float y\n"
                               "obj_info o\nproperty float z\n" + face + "end_header\n" + body),
                   expected);
  EXPECT_TRIANGLES(import_text("blank_in_header.ply", "ply\nformat ascii 1.0\n\n" + vertex + "\n" + face +
                                                          "\n\nend_header\n" + body),
                   expected);
  // An element Assimp does not know, before the faces: Assimp reads its
  // count as 0 and would read its lines as faces.
  EXPECT_TRIANGLES(import_text("unknown_element.ply", "ply\nformat ascii 1.0\n" + vertex +
                                                          "element junk 2\nproperty int a\nproperty list uchar int b\n" +
                                                          face + "end_header\n0 0 0\n1 0 0\n0 1 0\n7 2 8 9\n8 0\n3 0 1 2\n"),
                   expected);
  // Comment text that looks like an element line never reaches Assimp.
  EXPECT_TRIANGLES(import_text("phantom.ply", "ply\nformat ascii 1.0\ncomment element face 4000000000\ncomment\n" +
                                                  vertex + face + "end_header\n" + body),
                   expected);
  // Spacing, tabs and sized type names.
  EXPECT_TRIANGLES(import_text("spacing.ply", "ply\nformat   ascii 1.0\nelement\tvertex 3\nproperty float32 x\n"
                                              "property  float32 y\nproperty float32 z \n"
                                              "element face 1\nproperty list uint8 int32 vertex_indices\nend_header  \n" +
                                                  body),
                   expected);
}

std::string binary_ply(bool big_endian, const std::string& terminator = "\n") {
  std::string s = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 4\nproperty list uchar int vertex_indices\nend_header" +
                  terminator;
  for (const Vec3f& v : {A, B, C, D, E, F, G}) {
    put_f32(s, v.x, big_endian);
    put_f32(s, v.y, big_endian);
    put_f32(s, v.z, big_endian);
  }
  const std::vector<std::vector<std::uint32_t>> faces = {{0, 1, 2}, {0, 1, 2, 3}, {0, 1, 2, 4, 3}, {5, 6, 1}};
  for (const auto& f : faces) {
    put_u8(s, static_cast<std::uint8_t>(f.size()));
    for (std::uint32_t i : f) put_u32(s, i, big_endian);
  }
  return s;
}

TEST(ImportPly, BinaryLittleAndBigEndian) {
  EXPECT_TRIANGLES(import_text("le.ply", binary_ply(false)), fans(ply_polygons()));
  EXPECT_TRIANGLES(import_text("be.ply", binary_ply(true)), fans(ply_polygons()));
  EXPECT_TRIANGLES(import_text("crlf.ply", binary_ply(false, "\r\n")), fans(ply_polygons()));
}

TEST(ImportPly, BinaryBodyStartingWithByte0A) {
  // Assimp 5.2 drops a first body byte of 0x0A after an "end_header\n"; the
  // guard rewrites the header end so such a (valid) file reads correctly.
  const Vec3f first{float_from_bits(0x3f80000au), 0, 0};  // little-endian bytes 0a 00 80 3f
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3f& v : {first, B, D}) {
    put_f32(s, v.x);
    put_f32(s, v.y);
    put_f32(s, v.z);
  }
  put_u8(s, 3);
  for (std::uint32_t i : {0u, 1u, 2u}) put_u32(s, i);
  ASSERT_EQ(s[s.find("end_header\n") + 11], '\x0a');
  EXPECT_TRIANGLES(import_text("byte0a.ply", s), fans({{first, B, D}}));
}

TEST(ImportPly, DoublesShortsAndOtherTypes) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty short s\nelement face 1\nproperty list ushort uint vertex_index\nend_header\n";
  for (const Vec3f& v : {A, C, G}) {
    for (double d : {double(v.x), double(v.y), double(v.z)}) {
      std::uint64_t bits;
      std::memcpy(&bits, &d, 8);
      put_u64(s, bits);
    }
    put_u16(s, 0xBEEF);
  }
  put_u16(s, 3);
  for (std::uint32_t i : {2u, 1u, 0u}) put_u32(s, i);
  EXPECT_TRIANGLES(import_text("types.ply", s), fans({{G, C, A}}));
}

TEST(ImportPly, LargeBinaryFileAcrossAssimpsReadBlocks) {
  // Over 1 MiB: Assimp reads PLY in 1 MiB blocks.
  const std::uint32_t n = 100000;
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(n - 2) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<Vec3f> v(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    v[i] = {static_cast<float>(i), static_cast<float>(i % 7) * 0.25f, -static_cast<float>(i % 13)};
    put_f32(s, v[i].x);
    put_f32(s, v[i].y);
    put_f32(s, v[i].z);
  }
  std::vector<Corners> expected;
  for (std::uint32_t i = 0; i + 2 < n; ++i) {
    put_u8(s, 3);
    put_u32(s, i);
    put_u32(s, i + 2);
    put_u32(s, i + 1);
    expected.push_back({v[i], v[i + 2], v[i + 1]});
  }
  ASSERT_GT(s.size(), 2u << 20);
  EXPECT_EQ(corners(import_text("large.ply", s)), expected);
}

TEST(ImportPly, LargeAsciiFileAcrossAssimpsReadBlocks) {
  const std::uint32_t n = 50000;
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(n) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(n - 2) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<Vec3f> v(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const bool odd = i % 2 == 1;
    v[i] = {static_cast<float>(i) + (odd ? 0.5f : 0.0f), static_cast<float>(i % 11), 1000.25f - static_cast<float>(i % 5)};
    s += std::to_string(i) + (odd ? ".5 " : " ") + std::to_string(i % 11) + " " + std::to_string(1000 - i % 5) + ".25\n";
  }
  std::vector<Corners> expected;
  for (std::uint32_t i = 0; i + 2 < n; ++i) {
    s += "3 " + std::to_string(i + 1) + " " + std::to_string(i) + " " + std::to_string(i + 2) + "\n";
    expected.push_back({v[i + 1], v[i], v[i + 2]});
  }
  ASSERT_GT(s.size(), 1u << 20);
  EXPECT_EQ(corners(import_text("large_ascii.ply", s)), expected);
}

TEST(ImportPly, VerticesOnlyGiveAnEmptyMesh) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n1 1 1\n";
  EXPECT_EQ(import_text("cloud.ply", text).triangle_count(), 0u);
}

// --- OFF ---------------------------------------------------------------------

TEST(ImportOff, PolygonsAndComments) {
  const std::string text =
      "OFF\n"
      "# a comment line\n"
      "7 4 0\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 1.5 0\n2 0 1\n2 1 1\n"
      "3 0 1 2\n"
      "4 0 1 2 3  0.5 0.5 0.5\n"  // a face colour after the indices
      "5 0 1 2 4 3\n"
      "3 5 6 1\n";
  const TriangleMesh mesh = import_text("a.off", text);
  EXPECT_TRIANGLES(mesh, fans(ply_polygons()));
  EXPECT_EQ(mesh.positions, (std::vector<Vec3f>{A, B, C, D, E, F, G}));
}

TEST(ImportOff, HeaderAndCountsOnOneLineOrNoHeader) {
  const std::string body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 3 2 1 0\n";
  EXPECT_TRIANGLES(import_text("oneline.off", "OFF 4 1 0\n" + body), fans({{D, C, B, A}}));
  EXPECT_TRIANGLES(import_text("noheader.off", "3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 2 1 0\n"), fans({{C, B, A}}));
  EXPECT_TRIANGLES(import_text("crlf.off", "OFF\r\n4 1 0\r\n0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n4 3 2 1 0\r\n"),
                   fans({{D, C, B, A}}));
  EXPECT_TRIANGLES(import_text("colour.off", "COFF\n3 1 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n3 0 1 2\n"),
                   fans({{A, B, D}}));
}

// --- STL ---------------------------------------------------------------------

TEST(ImportStl, AsciiSolidsAreConcatenated) {
  const std::string text =
      "solid first\n"
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n"
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\n"
      "endsolid first\n"
      "solid second\n"
      " facet normal 0 0 1\n  outer loop\n   vertex 2 0 1\n   vertex 2 1 1\n   vertex 1 0 0\n  endloop\n endfacet\n"
      "endsolid second\n";
  const TriangleMesh mesh = import_text("a.stl", text);
  EXPECT_TRIANGLES(mesh, fans({{A, B, C}, {A, C, D}, {F, G, B}}));
  EXPECT_EQ(mesh.positions.size(), 9u);  // three corners per facet, never shared
}

TEST(ImportStl, Binary) {
  std::string s(80, ' ');
  s.replace(0, 12, "binary rtacc");
  put_u32(s, 2);
  for (const Corners& t : std::vector<Corners>{{A, B, C}, {F, G, B}}) {
    for (int k = 0; k < 3; ++k) put_f32(s, 0.0f);  // normal
    for (const Vec3f& v : t) {
      put_f32(s, v.x);
      put_f32(s, v.y);
      put_f32(s, v.z);
    }
    put_u16(s, 0);
  }
  EXPECT_TRIANGLES(import_text("b.stl", s), fans({{A, B, C}, {F, G, B}}));
}

TEST(ImportStl, EmptySolidGivesAnEmptyMesh) {
  EXPECT_EQ(import_text("empty.stl", "solid nothing\nendsolid nothing\n").triangle_count(), 0u);
}

// --- glTF --------------------------------------------------------------------

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t n = std::uint32_t(std::uint8_t(bytes[i])) << 16 | std::uint32_t(std::uint8_t(bytes[i + 1])) << 8 |
                            std::uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += table[(n >> (6 * k)) & 63];
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t n = std::uint32_t(std::uint8_t(bytes[i])) << 16;
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t n = std::uint32_t(std::uint8_t(bytes[i])) << 16 | std::uint32_t(std::uint8_t(bytes[i + 1])) << 8;
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += table[(n >> 6) & 63];
    out += '=';
  }
  return out;
}

// Buffer: 5 positions (A B C D E), then 6 uint16 indices (0 1 2, 0 2 3),
// padded to 4 bytes.
std::string gltf_buffer() {
  std::string s;
  for (const Vec3f& v : {A, B, C, D, E}) {
    put_f32(s, v.x);
    put_f32(s, v.y);
    put_f32(s, v.z);
  }
  for (std::uint16_t i : {0, 1, 2, 0, 2, 3}) put_u16(s, i);
  return s;
}

// Accessor 3: the three positions C D E.
const char* kAccessorCDE = R"(,{"bufferView":0,"byteOffset":24,"componentType":5126,"count":3,"type":"VEC3","min":[0,1,0],"max":[1,1.5,0]})";

std::string gltf(const std::string& meshes, const std::string& nodes, const std::string& scene_nodes,
                 const std::string& extra_accessors = "") {
  const std::string buffer = gltf_buffer();
  return R"({"asset":{"version":"2.0"},)"
         R"("buffers":[{"byteLength":)" + std::to_string(buffer.size()) +
         R"(,"uri":"data:application/octet-stream;base64,)" + base64(buffer) + R"("}],)"
         R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":60},{"buffer":0,"byteOffset":60,"byteLength":12}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":5,"type":"VEC3","min":[0,0,0],"max":[1,1.5,0]},)"
         R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"},)"
         R"({"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})" +
         extra_accessors + R"(],)"
         R"("meshes":[)" + meshes + R"(],"nodes":[)" + nodes + R"(],"scenes":[{"nodes":[)" + scene_nodes +
         R"(]}],"scene":0})";
}

TEST(ImportGltf, OneMeshPerPrimitiveInFirstUseOrderWithoutNodeTransforms) {
  // Mesh 0: an indexed quad (A B C D) and a triangle C D E; mesh 1: A B C.
  // Node 0 (translated) uses mesh 1, nodes 1 (scaled) and 2 use mesh 0.
  const std::string meshes =
      R"({"primitives":[{"attributes":{"POSITION":0},"indices":1},{"attributes":{"POSITION":3}}]},)"
      R"({"primitives":[{"attributes":{"POSITION":2}}]})";
  const std::string nodes = R"({"mesh":1,"translation":[10,0,0]},{"mesh":0,"scale":[3,3,3]},{"mesh":0})";
  const TriangleMesh mesh = import_text("a.gltf", gltf(meshes, nodes, "0,1,2", kAccessorCDE));
  // Positions as stored (no node transform); each glTF mesh once, in the
  // order the node tree first uses it; primitives in order.
  EXPECT_TRIANGLES(mesh, fans({{A, B, C}, {A, B, C, D}, {C, D, E}}));
}

TEST(ImportGltf, ChildNodesMeshesComeBeforeTheirParentsMesh) {
  const std::string meshes = R"({"primitives":[{"attributes":{"POSITION":2}}]},{"primitives":[{"attributes":{"POSITION":3}}]})";
  const std::string nodes = R"({"mesh":0,"children":[1]},{"mesh":1})";
  const TriangleMesh mesh = import_text("tree.gltf", gltf(meshes, nodes, "0", kAccessorCDE));
  EXPECT_TRIANGLES(mesh, fans({{C, D, E}, {A, B, C}}));
}

TEST(ImportGltf, TriangleStripsAndFansAreConvertedByAssimp) {
  const std::string meshes =
      R"({"primitives":[{"attributes":{"POSITION":0},"mode":5}]},)"  // strip over A B C D E
      R"({"primitives":[{"attributes":{"POSITION":0},"mode":6}]},)"  // fan over A B C D E
      R"({"primitives":[{"attributes":{"POSITION":0},"mode":1}]})";  // lines: no triangles
  const TriangleMesh mesh = import_text("strips.gltf", gltf(meshes, R"({"mesh":0},{"mesh":1},{"mesh":2})", "0,1,2"));
  // Assimp's strip order: (0,1,2), (2,1,3), (2,3,4); fan: (0,1,2), (0,2,3), (0,3,4).
  EXPECT_TRIANGLES(mesh, (std::vector<Corners>{{A, B, C}, {C, B, D}, {C, D, E}, {A, B, C}, {A, C, D}, {A, D, E}}));
}

TEST(ImportGltf, MeshesNoNodeUsesAreNotImported) {
  const std::string meshes =
      R"({"primitives":[{"attributes":{"POSITION":2}}]},{"primitives":[{"attributes":{"POSITION":0},"indices":1}]})";
  const TriangleMesh mesh = import_text("unused.gltf", gltf(meshes, R"({"mesh":1})", "0"));
  EXPECT_TRIANGLES(mesh, fans({{A, B, C}, {A, C, D}}));
}

// --- write_obj ---------------------------------------------------------------

TEST(WriteObj, WritesOneBasedFacesAndRoundTrips) {
  TriangleMesh mesh;
  mesh.positions = {A, B, C, D, E, F, G};
  mesh.indices = {{0, 1, 2}, {2, 3, 0}, {4, 5, 6}, {6, 6, 1}};
  const fs::path file = scratch() / "written.obj";
  write_obj(mesh, file);
  const std::string text = read_bytes(file);
  EXPECT_NE(text.find("\nv 0.5 1.5 0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nf 1 2 3\nf 3 4 1\nf 5 6 7\nf 7 7 2\n"), std::string::npos) << text;
  EXPECT_EQ(corners(import_mesh(file)), corners(mesh));
}

std::vector<float> random_floats(std::size_t n, std::uint32_t seed, bool any_exponent) {
  std::mt19937 rng(seed);
  std::vector<float> out;
  while (out.size() < n) {
    float f;
    if (any_exponent) {
      f = float_from_bits(static_cast<std::uint32_t>(rng()));
      if (!std::isfinite(f)) continue;
    } else {
      f = std::uniform_real_distribution<float>(-1000.0f, 1000.0f)(rng);
    }
    out.push_back(f);
  }
  return out;
}

void expect_bitwise_round_trip(const std::vector<float>& values, const std::string& name) {
  TriangleMesh mesh;
  for (std::size_t i = 0; i + 2 < values.size(); i += 3) mesh.positions.emplace_back(values[i], values[i + 1], values[i + 2]);
  for (std::uint32_t t = 0; t + 2 < mesh.positions.size(); t += 3) mesh.indices.push_back({t, t + 1, t + 2});
  const fs::path file = scratch() / name;
  write_obj(mesh, file);
  const TriangleMesh back = import_mesh(file);
  const auto expected = corners(mesh);
  const auto actual = corners(back);
  ASSERT_EQ(actual.size(), expected.size());
  std::size_t mismatches = 0;
  for (std::size_t t = 0; t < expected.size(); ++t)
    for (int k = 0; k < 3; ++k)
      for (int axis = 0; axis < 3; ++axis) {
        const float a = expected[t][k][axis], b = actual[t][k][axis];
        if (bits_of(a) != bits_of(b) && !(std::isnan(a) && std::isnan(b))) {
          if (++mismatches <= 5) ADD_FAILURE() << "wrote " << a << " (0x" << std::hex << bits_of(a) << "), read " << b;
        }
      }
  EXPECT_EQ(mismatches, 0u);
}

TEST(WriteObj, RoundTripIsBitExactForOrdinaryCoordinates) {
  expect_bitwise_round_trip(random_floats(30000, 7, false), "ordinary.obj");
}

TEST(WriteObj, RoundTripIsBitExactForAnyFiniteFloat) {
  std::vector<float> values = random_floats(30000, 11, true);
  for (float f : {0.0f, -0.0f, std::numeric_limits<float>::min(), std::numeric_limits<float>::denorm_min(),
                  -std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max(),
                  std::numeric_limits<float>::lowest(), 16777217.0f, 1e-8f, 1e18f, 9.2233720e18f, 3e38f})
    values.push_back(f);
  while (values.size() % 9 != 0) values.push_back(1.0f);
  expect_bitwise_round_trip(values, "any.obj");
}

TEST(WriteObj, NonFiniteCoordinatesStayNonFinite) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  TriangleMesh mesh;
  mesh.positions = {{inf, 0, 0}, {-inf, 1, 0}, {nan, 0, 1}};
  mesh.indices = {{0, 1, 2}};
  const fs::path file = scratch() / "nonfinite.obj";
  write_obj(mesh, file);
  const TriangleMesh back = import_mesh(file);
  ASSERT_EQ(back.triangle_count(), 1u);
  const Corners c = corners(back)[0];
  EXPECT_EQ(c[0].x, inf);
  EXPECT_EQ(c[1].x, -inf);
  EXPECT_TRUE(std::isnan(c[2].x));  // the NaN payload is not kept
}

TEST(WriteObj, EmptyMeshRoundTrips) {
  const fs::path file = scratch() / "empty.obj";
  write_obj(TriangleMesh{}, file);
  const TriangleMesh back = import_mesh(file);
  EXPECT_EQ(back.triangle_count(), 0u);
  EXPECT_TRUE(back.positions.empty());
}

TEST(WriteObj, Errors) {
  TriangleMesh mesh;
  mesh.positions = {A, B, C};
  mesh.indices = {{0, 1, 2}};
  const fs::path missing_dir = scratch() / "no_such_dir" / "out.obj";
  expect_io_error([&] { write_obj(mesh, missing_dir); }, missing_dir, {"does not exist"});

  mesh.indices.push_back({0, 1, 3});
  const fs::path file = scratch() / "bad_index.obj";
  expect_io_error([&] { write_obj(mesh, file); }, file, {"triangle 1", "vertex index 3", "3 vertices"});

  if (fs::exists("/dev/full")) {
    mesh.indices.pop_back();
    expect_io_error([&] { write_obj(mesh, "/dev/full"); }, "/dev/full", {"write failed"});
  }
}

}  // namespace
}  // namespace rtaccel::io::test
