// Writes the committed seed corpus, fuzz/corpus/<target>/: valid files made
// by the library's own writers, small hand-written meshes in each format,
// and build_trace scenes in the fuzz_scene.hpp layout. Run by hand when the
// seeds need to change (docs/fuzzing.md):
//   build-fuzz/fuzz/fuzz_make_seeds fuzz/corpus
#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_scene.hpp"
#include "rtaccel/io/mesh_import.hpp"
#include "rtaccel/io/ray_files.hpp"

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
  write_bytes(dir / "version2.hits", std::string("HITS\2\0\0\0\0\0\0\0\0\0\0\0", 16));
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
