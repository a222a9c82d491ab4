// Writes the committed seed corpus, fuzz/corpus/<target>/: valid files made
// by the library's own writers, small hand-written meshes in each format,
// build_trace scenes in the fuzz_scene.hpp layout, and scene programs in
// fuzz_scene_build.cpp's layout. Run by hand when the
// seeds need to change (docs/fuzzing.md):
//   build-fuzz/fuzz/fuzz_make_seeds fuzz/corpus
#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_scene.hpp"
#include "rtaccel/io/mesh_import.hpp"
#include "rtaccel/io/ray_files.hpp"
#include "rtaccel/saved_structure.hpp"

namespace {

namespace fs = std::filesystem;
using namespace rtaccel;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

void ray_seeds(const fs::path& dir) {
  io::write_rays(dir / "empty.rays", {});
  const std::vector<Ray> one = {Ray{{0, 0, -1}, 0, {0, 0, 1}, kInf}};
  io::write_rays(dir / "one.rays", one);
  const std::vector<Ray> odd = {Ray{{kNaN, 1, 2}, -kInf, {0, -0.0f, 1e-40f}, std::numeric_limits<float>::max()},
                                Ray{{1e30f, -1e30f, 0}, 2, {1, 1, 1}, 1}, Ray{{0, 0, 0}, 0, {0, 0, 0}, 0}};
  io::write_rays(dir / "odd_values.rays", odd);
  // Rejected files the fuzzer can mutate towards valid ones.
  const std::vector<Hit> hit = {Hit{1, 0, 0.25f, 0.5f}};
  io::write_hits(dir / "hits_magic.rays", hit);
  std::string truncated = std::string("RAYS\1\0\0\0\2\0\0\0\0\0\0\0", 16) + std::string(40, '\0');
  write_bytes(dir / "truncated.rays", truncated);
}

void hit_seeds(const fs::path& dir) {
  io::write_hits(dir / "empty.hits", {});
  const std::vector<Hit> hits = {Hit{1.5f, 0, 0.25f, 0.5f}, Hit{}, Hit{0, 0, 0, 0}, Hit{kNaN, 7, -0.0f, 1e-40f}};
  io::write_hits(dir / "mixed.hits", hits);
  const std::vector<Ray> ray = {Ray{}};
  io::write_rays(dir / "rays_magic.hits", ray);
  std::vector<Hit> scene_hits = hits;
  scene_hits[0].geom = 3;
  scene_hits[0].inst = 0;
  scene_hits[3].geom = 0xFFFFFFFE;
  io::write_scene_hits(dir / "scene.hits", scene_hits);
  write_bytes(dir / "version3.hits", std::string("HITS\3\0\0\0\0\0\0\0\0\0\0\0", 16));
  // A version-2 header over a version-1 body: 4 records of 16 bytes are not a whole number of 24-byte ones.
  std::string mismatched = std::string("HITS\2\0\0\0\4\0\0\0\0\0\0\0", 16) + std::string(64, '\0');
  write_bytes(dir / "version2_short.hits", mismatched);
}

void obj_seeds(const fs::path& dir) {
  TriangleMesh tetra;
  tetra.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.indices = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  io::write_obj(tetra, dir / "tetra_writer.obj");
  write_bytes(dir / "quad_negative.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n");
  write_bytes(dir / "groups.obj",
              "mtllib missing.mtl\no a\nusemtl m1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng g1\nusemtl m2\n"
              "v 0 0 1\nf 1 2 4\no b\nf 2/1 3/1 4/1\no a\nusemtl m1\nf 1//1 3//1 4//1\n");
  write_bytes(dir / "texture_normals.obj",
              "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n");
  write_bytes(dir / "points_lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1\nl 1 2 3\n");
  write_bytes(dir / "comments_only.obj", "# nothing\no empty\ns off\n\n");
  write_bytes(dir / "pentagon_floats.obj",
              "v -1.5e3 2.25 .5\nv 1e-7 -0 3\nv 4 5 6e2\nv 7 -8 9\nv 1 1 1\nf 1 2 3 4 5\n");
}

const char* const kPlyAsciiHeader =
    "ply\nformat ascii 1.0\ncomment made by make_seeds\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";

std::string binary_ply(bool little_endian) {
  std::string header = std::string("ply\nformat ") + (little_endian ? "binary_little_endian" : "binary_big_endian") +
                       " 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                       "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string body;
  auto put32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) body += static_cast<char>(v >> (8 * (little_endian ? i : 3 - i)));
  };
  const float coords[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float c : coords) put32(std::bit_cast<std::uint32_t>(c));
  body += static_cast<char>(3);
  for (std::uint32_t i : {0u, 1u, 2u}) put32(i);
  return header + body;
}

void ply_seeds(const fs::path& dir) {
  write_bytes(dir / "quad_ascii.ply", std::string(kPlyAsciiHeader) + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n4 0 1 2 3\n");
  write_bytes(dir / "tri_binary_le.ply", binary_ply(true));
  write_bytes(dir / "tri_binary_be.ply", binary_ply(false));
  write_bytes(dir / "extra_elements.ply",
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
              "property uchar red\nelement face 1\nproperty list uint8 uint32 vertex_index\nproperty float quality\n"
              "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
              "0 0 0 255\n1 0 0 0\n0 1 0 7\n3 0 1 2 0.5\n0 1\n");
  write_bytes(dir / "point_cloud.ply",
              "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
              "end_header\n0 0 0\n1 2 3\n");
}

void off_seeds(const fs::path& dir) {
  write_bytes(dir / "tetra.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n");
  write_bytes(dir / "comments_polygon.off", "OFF\n# a comment\n5 1 0\n\n0 0 0\n1 0 0\n1 1 0\n0.5 1.5 0\n0 1 0\n"
                                            "5 0 1 2 3 4\n");
  write_bytes(dir / "counts_on_first_line.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write_bytes(dir / "colored.off", "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n");
}

// Bytes in the fuzz_scene.hpp layout.
struct SceneBytes {
  std::string bytes;
  SceneBytes& u8(int v) { bytes += static_cast<char>(v); return *this; }
  SceneBytes& u16(int v) { return u8(v & 0xFF).u8(v >> 8); }
  SceneBytes& f32(float f) {
    const auto bits = std::bit_cast<std::uint32_t>(f);
    for (int i = 0; i < 4; ++i) u8(static_cast<int>((bits >> (8 * i)) & 0xFF));
    return *this;
  }
  // Lattice coordinates: c quarters.
  SceneBytes& point(int x, int y, int z) { return u8(x & 0xFF).u8(y & 0xFF).u8(z & 0xFF); }
  SceneBytes& tri(int a, int b, int c) { return u8(a).u8(b).u8(c); }
};

// Two unit squares (four triangles, shared edges) and a tetrahedron above.
SceneBytes& lattice_mesh(SceneBytes& s) {
  s.u8(9).u16(8);
  s.point(0, 0, 0).point(4, 0, 0).point(4, 4, 0).point(0, 4, 0).point(8, 0, 0).point(8, 4, 0);
  s.point(2, 2, 4).point(6, 2, 4).point(2, 6, 4);
  s.tri(0, 1, 2).tri(0, 2, 3).tri(1, 4, 5).tri(1, 5, 2).tri(6, 7, 8).tri(0, 6, 7).tri(1, 2, 1).tri(0, 1, 0xFE);
  return s;
}

// Rays at the mesh's vertices, edges and faces, and some odd ones.
SceneBytes& lattice_rays(SceneBytes& s) {
  s.u8(1).point(2, 2, 20).u8(0).u8(255).u8(0);          // at a vertex shared by two triangles
  s.u8(1).point(-4, 1, 20).u8(0).u8(128).u8(128);       // at the shared diagonal
  s.u8(1 | 2 << 5).point(1, 1, 20).u8(4).u8(85).u8(85); // centroid, tmax 1: t == tmax
  s.u8(2).point(3, -5, 10).u8(2);                        // at a vertex
  s.u8(3).point(4, 2, 16).u8(2 | 4);                     // straight down (-z), x on a shared edge
  s.point(4, 0, 0);                                      //   its length
  s.u8(3 | 3 << 2).point(-8, 2, 0).u8(0 | 8).point(1, 0, 0);  // along +x in the z = 0 plane, tmin -inf
  s.u8(0 | 5 << 5).point(1, 1, 1).point(0, 0, -1);       // tmax NaN
  s.u8(0 | 6 << 2).point(1, 1, 4).point(0, 0, -1);       // tmin 0.5
  s.u8(0).point(1, 1, 4).point(0, 0, 0);                 // zero direction
  return s;
}

void build_trace_seeds(const fs::path& dir) {
  auto save = [&](const std::string& name, const SceneBytes& s) { write_bytes(dir / name, s.bytes); };
  {
    SceneBytes s;
    s.u8(0).u8(0);
    save("lattice_default", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;
    s.u8(1 | 1 << 1 | 1 << 3 | 1 << 5).u8(1 << 2);  // Moller-Trumbore, 1 grid cell, 2 bins, leaves of 1
    save("lattice_small_structures", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;
    s.u8(2 << 1 | 3 << 3 | 3 << 5 | 0x80).u8(2 << 2);  // 8 cells, 64 bins, leaves of 16, depth 3
    save("lattice_depth3", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;
    s.u8(3 << 1).u8(2).f32(1e-20f);  // tiny scale
    save("lattice_scale_tiny", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;
    s.u8(0).u8(1 << 4);  // the wide BVHs over a Morton tree
    save("lattice_morton", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;
    s.u8(0x80).u8(1 << 4 | 2).f32(1e35f);  // Morton, depth 3, huge scale
    save("lattice_morton_depth3_huge", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;
    s.u8(0).u8(2).f32(1e35f);  // huge scale: overflowing extents
    save("lattice_scale_huge", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;
    s.u8(1 << 1).u8(3).f32(4096.0f);  // far from the origin: coarse float spacing
    save("lattice_offset_far", lattice_rays(lattice_mesh(s)));
  }
  {
    SceneBytes s;  // specials in the vertices: NaN, inf, FLT_MAX, denormal
    s.u8(0).u8(0).u8(6).u16(4);
    s.point(-128, 0, 0).point(0, -127, 0).point(-125, 0, 0).point(0, -123, 0).point(0, 0, -123).point(4, 4, 0);
    s.tri(0, 1, 5).tri(2, 5, 3).tri(3, 4, 5).tri(5, 3, 0xFF);
    s.u8(1).point(1, 1, 8).u8(2).u8(85).u8(85).u8(0).point(0, 0, 8).point(0, 0, -1);
    save("special_values", s);
  }
  {
    SceneBytes s;  // raw float32 coordinates
    s.u8(0).u8(1).u8(3).u16(1);
    s.f32(0).f32(0).f32(0).f32(1).f32(0).f32(0).f32(0).f32(1).f32(0).tri(0, 1, 2);
    s.u8(0).f32(0.25f).f32(0.25f).f32(1).f32(0).f32(0).f32(-1);
    s.u8(7 << 2 | 7 << 5).f32(0.25f).f32(0.25f).f32(1).f32(0).f32(0).f32(-1).f32(1).f32(1);  // t == tmin == tmax
    save("raw_floats", s);
  }
}

// Programs in fuzz_scene_build.cpp's layout: op bytes and their operands.
// The writer tracks whether the top scene has committed, since a check reads
// one block of ray bytes per traced scene.
struct SceneProgram {
  std::string bytes;
  bool top_committed = false;

  explicit SceneProgram(int options) { u8(options); }
  SceneProgram& u8(int v) { bytes += static_cast<char>(v & 0xFF); return *this; }
  SceneProgram& raw(std::initializer_list<int> values) {
    for (int v : values) u8(v);
    return *this;
  }
  // Lattice points: quarters.
  SceneProgram& point(int x, int y, int z) { return u8(x).u8(y).u8(z); }

  // op 0: a mesh in scene 0, 1 (children) or 2 (top).
  SceneProgram& mesh(int scene, const std::vector<std::array<int, 3>>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, bool view) {
    u8(0).u8(scene).u8(static_cast<int>(vertices.size()) - 3).u8(static_cast<int>(triangles.size()) - 1).u8(view);
    for (const auto& v : vertices) point(v[0], v[1], v[2]);
    for (const auto& t : triangles) raw({t[0], t[1], t[2]});
    return *this;
  }
  // op 2: how 0 translate (3 quarters), 1 vertex to point, 2 scale (index),
  // 3 wrong size, 4 vertex to NaN, 5 back to rest.
  SceneProgram& move(int scene, int mesh_index, int how, std::initializer_list<int> operands = {}) {
    u8(2).u8(scene).u8(mesh_index).u8(how);
    return raw(operands);
  }
  // op 3: child byte (0 child 0, 1 child 1, 7 nested, 15 never committed,
  // 23 empty), transform bytes, mask selector.
  SceneProgram& instance(int child, const std::string& transform, int mask = 0) {
    u8(3).u8(child);
    bytes += transform;
    return u8(mask);
  }
  SceneProgram& set_transform(int which, const std::string& transform) {
    u8(4).u8(which);
    bytes += transform;
    return *this;
  }
  // op 5: target (bit 0 instance; else mesh of scene target >> 1), index,
  // what (0 disable, 1 enable, 2 remove, 3 mask), mask selector.
  SceneProgram& toggle(int target, int index, int what, int mask = 0) { return raw({5, target, index, what, mask}); }
  SceneProgram& commit_child(int child) {
    u8(6).u8(child);
    if (top_committed) rays(child + 5);
    return rays(child);
  }
  SceneProgram& commit_top(bool succeeds) {
    u8(7);
    if (top_committed) rays(3);
    if (succeeds) {
      top_committed = true;
      rays(4);
    }
    return *this;
  }
  // Eight rays: aimed at targets from lattice origins, one ending exactly at
  // its target (tmax 1), a free ray, one from a target, an axis-aligned one.
  SceneProgram& rays(int salt) {
    for (int i = 0; i < 5; ++i) u8(0).point(40 - 16 * i, 36 + 3 * salt, -40 + 20 * i).u8(7 * i + salt).u8(i);
    raw({0 | 2 << 5}).point(0, 0, 60).u8(2 + salt).u8(0);            // tmax 1: the hit at t == tmax
    raw({1}).point(-60, 1, 2).point(16, 0, 1).u8(1);                   // free
    raw({3 | 2 << 2}).point(2, 2, 40).u8(2 | 4).u8(0);                 // -z, tmin 1e-4
    return *this;
  }
};

// Transforms in fuzz_scene_build.cpp's layout.
std::string transform_bytes(std::initializer_list<int> values) {
  std::string out;
  for (int v : values) out += static_cast<char>(v & 0xFF);
  return out;
}
std::string identity() { return transform_bytes({0}); }
std::string translate(int x, int y, int z) { return transform_bytes({1, x, y, z}); }
// Axis (quarters), angle (256ths of a turn), scale index (fuzz_scene_build's
// table: 0 1, 1 2, 2 0.5, 4 1e-3, 5 1e3, 8 1e-20, 9 1e20, 12 1e-38, 13 1e38,
// 14 -1), offset (quarters).
std::string turn(std::array<int, 3> axis, int angle, int scale, std::array<int, 3> offset) {
  return transform_bytes({2, axis[0], axis[1], axis[2], angle, scale, offset[0], offset[1], offset[2]});
}
std::string stretch(std::array<int, 3> axis, int angle, std::array<int, 3> scales, std::array<int, 3> offset) {
  return transform_bytes({3, axis[0], axis[1], axis[2], angle, scales[0], scales[1], scales[2], offset[0], offset[1],
                          offset[2]});
}
// A turn with element `element` set to the lattice value `value` (-128 NaN, -127 inf, 0 zero).
std::string special(int element, int value) {
  return transform_bytes({5, 4, 1, 2, 30, 0, 8, 0, 0, element, value});
}
// A turn made singular: how 0 a zero row, 1 two equal rows, 2 a multiple, 3 all zero (<< 4).
std::string singular(int how) { return transform_bytes({6, 1, 4, 2, 50, 0, 0, 8, 0, how << 4}); }
std::string raw_floats(const std::array<float, 12>& m) {
  std::string out = transform_bytes({4});
  for (float f : m) {
    const auto bits = std::bit_cast<std::uint32_t>(f);
    for (int i = 0; i < 4; ++i) out += static_cast<char>((bits >> (8 * i)) & 0xFF);
  }
  return out;
}

const std::vector<std::array<int, 3>> kTetraVertices = {{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {0, 0, 4}};
const std::vector<std::array<int, 3>> kTetraTriangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
// Two unit squares sharing an edge, a sliver and a triangle with an index out of range.
const std::vector<std::array<int, 3>> kSquaresVertices = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {8, 0, 0}, {8, 4, 0}};
const std::vector<std::array<int, 3>> kSquaresTriangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}, {0, 1, 4}, {0, 1, 0xFE}};

// Both children with meshes (an owned tetrahedron, a view of the squares),
// committed, instanced three times, plus a mesh of the top scene's own.
SceneProgram& basic_scene(SceneProgram& p) {
  p.mesh(0, kTetraVertices, kTetraTriangles, false).mesh(1, kSquaresVertices, kSquaresTriangles, true);
  p.commit_child(0).commit_child(1);
  p.instance(0, turn({1, 2, 3}, 40, 0, {8, 0, 0})).instance(1, stretch({0, 1, 0}, 64, {1, 2, 0}, {-8, 4, 2}), 1);
  p.instance(0, translate(0, -12, 4), 2).mesh(2, kTetraVertices, kTetraTriangles, true);
  return p.commit_top(true);
}

// Frames: the children's meshes move (a refit each, then a rebuild when a
// vertex turns NaN), transforms change, the top commits after the children.
SceneProgram& animate(SceneProgram& p) {
  basic_scene(p);
  p.move(0, 0, 0, {1, 2, 0}).move(1, 0, 2, {1}).commit_child(0).commit_child(1).commit_top(true);
  p.set_transform(0, turn({1, 2, 3}, 80, 2, {8, 2, 0})).set_transform(2, stretch({1, 0, 0}, 10, {4, 5, 0}, {0, 0, 0}));
  p.move(2, 0, 1, {1, 2, 2, 2}).commit_top(true);
  p.move(0, 0, 4, {3}).move(1, 0, 5).commit_child(0).commit_child(1).commit_top(true);
  return p;
}

void scene_build_seeds(const fs::path& dir) {
  auto save = [&](const std::string& name, const SceneProgram& p) { write_bytes(dir / name, p.bytes); };
  {
    SceneProgram p(0);  // bvh8, refit or rebuild
    save("instances_basic", basic_scene(p));
  }
  {
    SceneProgram p(0);
    save("animate_bvh8", animate(p));
  }
  {
    SceneProgram p(6 | 1 << 3);  // grid (cannot refit), always refit
    save("animate_grid", animate(p));
  }
  {
    SceneProgram p(5 | 2 << 3 | 32);  // bvh-sbvh, always rebuild, Moller-Trumbore
    save("animate_sbvh_moller_trumbore", animate(p));
  }
  {
    SceneProgram p(1 | 3 << 3 | 64);  // bvh4 portable kernel, rebuild on any SAH growth
    save("animate_bvh4_portable", animate(p));
  }
  {
    SceneProgram p(7);  // naive
    save("animate_naive", animate(p));
  }
  {
    SceneProgram p(0);  // transforms the scene must refuse, and extreme ones it may accept
    basic_scene(p);
    p.instance(0, special(5, -128)).instance(1, special(3, -127)).instance(0, singular(0)).instance(1, singular(1));
    p.instance(0, singular(2)).instance(0, singular(3)).set_transform(0, special(0, -126));
    p.set_transform(1, raw_floats({1e-30f, 0, 0, 0, 0, 1e30f, 0, 0, 0, 0, 1, 0}));
    p.instance(0, turn({0, 0, 4}, 20, 12, {4, 4, 4})).instance(1, turn({4, 0, 0}, 20, 13, {0, 0, 0}));
    p.instance(0, stretch({1, 1, 1}, 33, {8, 9, 0}, {100, -100, 50}));
    save("extreme_transforms", p.commit_top(true));
  }
  {
    SceneProgram p(0);  // commits that must fail, and leave the last commit answering
    basic_scene(p);
    p.instance(7, identity()).commit_top(false).toggle(1, 3, 2);
    p.instance(15, translate(4, 4, 4)).commit_top(false).toggle(1, 4, 1).commit_top(false).toggle(1, 4, 0);
    p.instance(23, identity()).commit_top(false).toggle(1, 5, 2).commit_top(true);
    save("failing_commits", p);
  }
  {
    SceneProgram p(2);  // bvh-sah: an instance of a child never committed, then committed
    p.mesh(1, kTetraVertices, kTetraTriangles, false).instance(1, identity()).commit_top(false);
    p.commit_child(1).commit_top(true);
    save("child_committed_late", p);
  }
  {
    SceneProgram p(0);  // vertex moves to NaN and infinity, an update of the wrong size, masks, disables, removes
    basic_scene(p);
    p.move(0, 0, 4, {0}).move(0, 0, 1, {2, -127, 0, 0}).move(0, 0, 3).commit_child(0);
    p.toggle(1, 0, 3, 1).toggle(1, 1, 0).toggle(0, 0, 3, 2).toggle(4, 0, 2).commit_child(0).commit_top(true);
    p.toggle(1, 1, 1).toggle(1, 2, 2).toggle(1, 2, 0).commit_top(true);
    save("moves_masks_removes", p);
  }
  {
    SceneProgram p(0);  // the child refits while the top scene still holds its last commit
    basic_scene(p);
    p.move(1, 0, 0, {12, 0, 8}).commit_child(1).commit_top(true);
    save("child_refits_before_top", p);
  }
}

// Saved structures (fuzz_structure_load.cpp's layout: a mode byte, then the
// file): bvh4 and bvh8 over a triangle, a cube and a small cluster, with the
// checksum fixed up (mode 1) and as they are (mode 0); an empty tree.
void structure_load_seeds(const fs::path& dir) {
  TriangleMesh one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.indices = {{0, 1, 2}};
  TriangleMesh cube;
  for (int i = 0; i < 8; ++i) cube.positions.push_back({float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
  cube.indices = {{0, 1, 3}, {0, 3, 2}, {4, 7, 5}, {4, 6, 7}, {0, 4, 5}, {0, 5, 1},
                  {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  TriangleMesh cluster;
  for (int i = 0; i < 60; ++i) {
    const float x = float(i % 5) * 0.2f, y = float((i / 5) % 4) * 0.25f, z = float(i / 20) * 0.3f;
    const auto base = static_cast<std::uint32_t>(cluster.positions.size());
    cluster.positions.push_back({x, y, z});
    cluster.positions.push_back({x + 0.15f, y, z + 0.05f});
    cluster.positions.push_back({x, y + 0.2f, z + 0.1f});
    cluster.indices.push_back({base, base + 1, base + 2});
  }
  const std::pair<const char*, const TriangleMesh*> meshes[] = {
      {"triangle", &one}, {"cube", &cube}, {"cluster", &cluster}, {"empty", nullptr}};
  const TriangleMesh empty;
  for (const char* accel : {"bvh4", "bvh8"}) {
    for (const auto& [name, mesh] : meshes) {
      BuildOptions options;
      options.accel = accel;
      options.threads = 1;
      const std::vector<std::byte> saved = save_structure(*make_accelerator(mesh ? *mesh : empty, options));
      const std::string file(reinterpret_cast<const char*>(saved.data()), saved.size());
      write_bytes(dir / (std::string(accel) + "_" + name + ".seed"), std::string(1, '\1') + file);
      if (mesh == &cube) write_bytes(dir / (std::string(accel) + "_cube_checked.seed"), std::string(1, '\0') + file);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (fuzz/corpus)\n", argv[0]);
    return 2;
  }
  const fs::path root = argv[1];
  const std::pair<const char*, void (*)(const fs::path&)> targets[] = {
      {"fuzz_rays_reader", ray_seeds},         {"fuzz_hits_reader", hit_seeds},
      {"fuzz_mesh_import_obj", obj_seeds},     {"fuzz_mesh_import_ply", ply_seeds},
      {"fuzz_mesh_import_off", off_seeds},     {"fuzz_build_trace", build_trace_seeds},
      {"fuzz_scene_build", scene_build_seeds},   {"fuzz_structure_load", structure_load_seeds},
  };
  try {
    for (const auto& [name, make] : targets) {
      fs::create_directories(root / name);
      make(root / name);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
