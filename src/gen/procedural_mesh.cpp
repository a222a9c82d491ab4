// The displaced icosphere behind the "sphere[:SUBDIVISIONS]" spec.
//
// Construction: the 20 faces of an icosahedron each carry a triangular grid
// of (n+1)(n+2)/2 points, n = subdivisions. A point of the grid is owned by
// the smallest feature it lies on: one of the 12 corners, one of the 30 edges
// (n-1 points each) or the face's interior ((n-1)(n-2)/2 points). Each owner
// computes its points' positions once and every face looks the shared ones
// up, so neighbouring triangles reference the same vertex indices and the
// mesh is closed by construction, not by welding coordinates afterwards.
//
// Positions are the grid points projected onto the unit sphere, then moved
// along their radius by a sum of three products of sines of increasing
// frequency. A radial displacement with a radius that stays positive cannot
// fold the surface (each triangle keeps its projection onto the sphere), so
// the mesh has no self-intersections and no degenerate triangles. The sines
// come from the C library: the last bit of a coordinate may differ between
// platforms, the connectivity never does.
#include "rtaccel/gen/procedural_mesh.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rtaccel::gen {
namespace {

struct Vec3d {
  double x, y, z;
};

Vec3d operator+(Vec3d a, Vec3d b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3d operator-(Vec3d a, Vec3d b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3d operator*(Vec3d a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(Vec3d a, Vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3d cross(Vec3d a, Vec3d b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec3d normalized(Vec3d a) { return a * (1.0 / std::sqrt(dot(a, a))); }

// The radius in the unit direction d: 1 plus bumps at three scales (large
// lobes, medium ridges, fine ripples), at most 0.155 in magnitude.
double radius(Vec3d d) {
  const double large = 0.09 * std::sin(3.0 * d.x + 0.5) * std::sin(3.0 * d.y + 1.3) * std::sin(3.0 * d.z + 2.1);
  const double medium = 0.045 * std::sin(9.0 * d.x + 4.0 * d.z) * std::sin(8.0 * d.y - 3.0 * d.x + 0.8);
  const double fine = 0.02 * std::sin(27.0 * (d.x - d.z) + 5.0 * d.y) * std::sin(23.0 * d.y + 11.0 * d.z);
  return 1.0 + large + medium + fine;
}

Vec3f on_surface(Vec3d point) {
  const Vec3d d = normalized(point);
  const Vec3d p = d * radius(d);
  return {float(p.x), float(p.y), float(p.z)};
}

// The regular icosahedron: vertices (0, +-1, +-phi) and their cyclic
// permutations, faces by the usual table (orientation fixed below).
std::array<Vec3d, 12> icosahedron_vertices() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  return {{{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
           {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
           {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}}};
}

constexpr std::array<std::array<std::uint32_t, 3>, 20> kIcosahedronFaces = {{
    {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
    {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
    {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
    {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1},
}};

[[noreturn]] void bad_spec(const std::string& spec, const std::string& problem) {
  throw std::invalid_argument("bad scene spec \"" + spec + "\": " + problem +
                              " (expected sphere or sphere:SUBDIVISIONS, SUBDIVISIONS from 1 to " +
                              std::to_string(kMaxSphereSubdivisions) + ")");
}

constexpr std::string_view kSpherePrefix = "sphere";

}  // namespace

TriangleMesh displaced_sphere(unsigned subdivisions) {
  if (subdivisions < 1 || subdivisions > kMaxSphereSubdivisions) {
    throw std::invalid_argument("displaced_sphere: subdivisions must be in [1, " +
                                std::to_string(kMaxSphereSubdivisions) + "], got " +
                                std::to_string(subdivisions));
  }
  const std::uint32_t n = subdivisions;
  const std::array<Vec3d, 12> corners = icosahedron_vertices();

  // Faces wound counter-clockwise seen from outside: the normal points away
  // from the centre.
  std::array<std::array<std::uint32_t, 3>, 20> faces = kIcosahedronFaces;
  for (auto& face : faces) {
    const Vec3d a = corners[face[0]], b = corners[face[1]], c = corners[face[2]];
    if (dot(cross(b - a, c - a), a + b + c) < 0.0) std::swap(face[1], face[2]);
  }

  // The 30 edges, numbered in order of first appearance.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_ids;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const auto& face : faces) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = face[k], b = face[(k + 1) % 3];
      const auto key = std::minmax(a, b);
      if (edge_ids.emplace(key, std::uint32_t(edges.size())).second) edges.push_back(key);
    }
  }

  const std::uint32_t edge_points = n - 1;
  const std::uint32_t interior_points = n >= 3 ? (n - 1) * (n - 2) / 2 : 0;
  const std::uint32_t first_edge_vertex = 12;
  const std::uint32_t first_interior_vertex = first_edge_vertex + 30 * edge_points;

  TriangleMesh mesh;
  mesh.positions.reserve(std::size_t(first_interior_vertex) + 20 * std::size_t(interior_points));
  mesh.indices.reserve(sphere_triangle_count(subdivisions));

  for (const Vec3d& corner : corners) mesh.positions.push_back(on_surface(corner));
  // Edge (a, b), a < b: its k-th point (k = 1 .. n-1) lies k/n of the way from a to b.
  for (const auto& [a, b] : edges) {
    for (std::uint32_t k = 1; k < n; ++k) {
      const double s = double(k) / double(n);
      mesh.positions.push_back(on_surface(corners[a] * (1.0 - s) + corners[b] * s));
    }
  }

  // grid[i * (n + 1) + j]: the vertex of face point (i, j), whose weights on
  // the face's corners (A, B, C) are (n - i - j, i, j).
  std::vector<std::uint32_t> grid(std::size_t(n + 1) * (n + 1));
  auto at = [&](std::uint32_t i, std::uint32_t j) -> std::uint32_t& { return grid[std::size_t(i) * (n + 1) + j]; };
  // The vertex on edge (x, y) at weight wy toward y (wx + wy = n, both > 0).
  auto edge_vertex = [&](std::uint32_t x, std::uint32_t y, std::uint32_t wy) {
    const std::uint32_t edge = edge_ids.at(std::minmax(x, y));
    const std::uint32_t k = x < y ? wy : n - wy;  // steps from the smaller corner
    return first_edge_vertex + edge * edge_points + (k - 1);
  };

  for (std::size_t f = 0; f < faces.size(); ++f) {
    const std::uint32_t A = faces[f][0], B = faces[f][1], C = faces[f][2];
    std::uint32_t next_interior = first_interior_vertex + std::uint32_t(f) * interior_points;
    for (std::uint32_t i = 0; i <= n; ++i) {
      for (std::uint32_t j = 0; i + j <= n; ++j) {
        const std::uint32_t wa = n - i - j;
        std::uint32_t& v = at(i, j);
        if (i == 0 && j == 0) {
          v = A;
        } else if (i == n) {
          v = B;
        } else if (j == n) {
          v = C;
        } else if (j == 0) {
          v = edge_vertex(A, B, i);
        } else if (i == 0) {
          v = edge_vertex(A, C, j);
        } else if (wa == 0) {
          v = edge_vertex(B, C, j);
        } else {
          v = next_interior++;
          const Vec3d p = (corners[A] * double(wa) + corners[B] * double(i) + corners[C] * double(j)) * (1.0 / n);
          mesh.positions.push_back(on_surface(p));
        }
      }
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      for (std::uint32_t j = 0; i + j < n; ++j) {
        mesh.indices.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
        if (i + j + 1 < n) mesh.indices.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    }
  }
  return mesh;
}

bool is_procedural_mesh_spec(const std::string& spec) {
  const std::string_view text(spec);
  return text == kSpherePrefix || (text.starts_with(kSpherePrefix) && text.size() > kSpherePrefix.size() &&
                                   text[kSpherePrefix.size()] == ':');
}

TriangleMesh procedural_mesh(const std::string& spec) {
  if (!is_procedural_mesh_spec(spec)) bad_spec(spec, "unknown scene kind");
  if (spec.size() == kSpherePrefix.size()) return displaced_sphere(kDefaultSphereSubdivisions);
  const std::string_view digits = std::string_view(spec).substr(kSpherePrefix.size() + 1);
  if (digits.empty()) bad_spec(spec, "missing SUBDIVISIONS");
  std::uint64_t value = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') bad_spec(spec, "SUBDIVISIONS must be a decimal integer, got \"" + std::string(digits) + "\"");
    value = value * 10 + std::uint64_t(c - '0');
    if (value > kMaxSphereSubdivisions) break;
  }
  if (value < 1 || value > kMaxSphereSubdivisions) bad_spec(spec, "SUBDIVISIONS out of range");
  return displaced_sphere(unsigned(value));
}

}  // namespace rtaccel::gen
