// Procedural triangle soups: "uniform:N[:SEED]" and "clustered:N[:SEED]".
//
// Both are built from the portable random source in random.hpp, so a spec
// names the same triangles on every platform.
#include "rtaccel/gen/scene_generators.hpp"

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "random.hpp"
#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/gen/subdivided_mesh.hpp"
#include "rtaccel/io/mesh_import.hpp"

namespace rtaccel::gen {
namespace {

constexpr std::size_t kMaxSpecTriangles = 50'000'000;

// Streams that separate the scene kinds for one seed.
constexpr std::uint64_t kUniformStream = 0x756e69666f726dull;    // "uniform"
constexpr std::uint64_t kClusteredStream = 0x636c757374657aull;  // "clustez"

// Cube root by Newton's method in double arithmetic only, so the triangle
// size below is the same float everywhere (std::cbrt may differ in the last
// bit between C libraries). x >= 1 here.
double portable_cbrt(double x) {
  // Start within a factor of two above the root (exponent steps are exact);
  // from there Newton's iteration decreases monotonically to the root.
  double y = 1.0;
  while (y * y * y < x) y *= 2.0;
  for (int i = 0; i < 100; ++i) {
    const double next = (2.0 * y + x / (y * y)) / 3.0;
    if (next == y) break;
    y = next;
  }
  return y;
}

// N^(-1/3): the mean spacing of N points spread uniformly over the unit cube.
float spacing(std::size_t count) {
  return float(1.0 / portable_cbrt(double(count < 1 ? 1 : count)));
}

// Appends one triangle with centroid `centre` (up to rounding) whose vertices
// are offsets uniform in a cube of side `size`, recentred on zero. Draws
// again in the (astronomically rare) case of an exactly degenerate triangle,
// so every generated triangle is valid.
void add_triangle(TriangleMesh& mesh, Random& random, Vec3f centre, float size) {
  std::array<Vec3f, 3> offsets;
  for (;;) {
    for (Vec3f& offset : offsets) {
      offset = random.in_box(Vec3f(-0.5f * size), Vec3f(0.5f * size));
    }
    const Vec3f mean = (offsets[0] + offsets[1] + offsets[2]) / 3.0f;
    for (Vec3f& offset : offsets) offset -= mean;
    const Vec3f n = cross(offsets[1] - offsets[0], offsets[2] - offsets[0]);
    if (n.x != 0.0f || n.y != 0.0f || n.z != 0.0f) break;
  }
  const auto first = static_cast<std::uint32_t>(mesh.positions.size());
  for (const Vec3f& offset : offsets) mesh.positions.push_back(centre + offset);
  mesh.indices.push_back({first, first + 1, first + 2});
}

void reserve(TriangleMesh& mesh, std::size_t count) {
  mesh.positions.reserve(3 * count);
  mesh.indices.reserve(count);
}

bool inside_unit_cube(Vec3f p) {
  return p.x >= 0.0f && p.x <= 1.0f && p.y >= 0.0f && p.y <= 1.0f && p.z >= 0.0f && p.z <= 1.0f;
}

// ---- spec parsing ----------------------------------------------------------

struct SceneSpec {
  enum class Kind { uniform, clustered } kind;
  std::size_t count = 0;
  std::uint64_t seed = 1;
};

constexpr std::string_view kUniformPrefix = "uniform:";
constexpr std::string_view kClusteredPrefix = "clustered:";

[[noreturn]] void bad_spec(const std::string& spec, const std::string& problem) {
  throw std::invalid_argument("bad scene spec \"" + spec + "\": " + problem +
                              " (expected uniform:N[:SEED] or clustered:N[:SEED])");
}

// Strict decimal: digits only (no sign, no spaces, no hex), value <= limit.
bool parse_decimal(std::string_view text, std::uint64_t limit, std::uint64_t& value) {
  if (text.empty() || text.size() > 20) return false;
  std::uint64_t result = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    const auto digit = std::uint64_t(c - '0');
    if (result > (limit - digit) / 10) return false;  // result * 10 + digit > limit
    result = result * 10 + digit;
  }
  value = result;
  return true;
}

SceneSpec parse_spec(const std::string& spec) {
  SceneSpec result;
  std::string_view rest(spec);
  if (rest.starts_with(kUniformPrefix)) {
    result.kind = SceneSpec::Kind::uniform;
    rest.remove_prefix(kUniformPrefix.size());
  } else if (rest.starts_with(kClusteredPrefix)) {
    result.kind = SceneSpec::Kind::clustered;
    rest.remove_prefix(kClusteredPrefix.size());
  } else {
    bad_spec(spec, "unknown scene kind");
  }

  const std::size_t colon = rest.find(':');
  const std::string_view count_text = rest.substr(0, colon);
  std::uint64_t count = 0;
  if (count_text.empty()) bad_spec(spec, "missing triangle count N");
  if (!parse_decimal(count_text, kMaxSpecTriangles, count) || count == 0) {
    bad_spec(spec, "triangle count N must be an integer from 1 to " +
                       std::to_string(kMaxSpecTriangles) + ", got \"" + std::string(count_text) +
                       "\"");
  }
  result.count = static_cast<std::size_t>(count);

  if (colon != std::string_view::npos) {
    const std::string_view seed_text = rest.substr(colon + 1);
    if (seed_text.find(':') != std::string_view::npos) bad_spec(spec, "too many fields");
    if (!parse_decimal(seed_text, UINT64_MAX, result.seed)) {
      bad_spec(spec, "SEED must be a non-negative integer below 2^64, got \"" +
                         std::string(seed_text) + "\"");
    }
  }
  return result;
}

}  // namespace

TriangleMesh uniform_triangles(std::size_t count, std::uint64_t seed) {
  // Vertex offsets uniform in a cube of side 0.75 * N^(-1/3). Two points
  // uniform in a cube of side s are 0.66 s apart on average, so the mean edge
  // is about 0.5 * N^(-1/3): half the mean centroid spacing. Neighbours
  // sometimes overlap and the cube is densely, evenly filled: a triangle soup.
  const float size = 0.75f * spacing(count);
  Random random(seed, kUniformStream);
  TriangleMesh mesh;
  reserve(mesh, count);
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3f centre = random.in_box(Vec3f(0.0f), Vec3f(1.0f));
    add_triangle(mesh, random, centre, size);
  }
  return mesh;
}

TriangleMesh clustered_triangles(std::size_t count, std::uint64_t seed) {
  // 16 Gaussian clusters with centres uniform in [0.15, 0.85]^3 and standard
  // deviations uniform in [0.02, 0.08]; each triangle picks a cluster
  // uniformly. A centroid falling outside the unit cube is drawn again (rather
  // than clamped, which would pile triangles onto the cube's faces). Clusters
  // are much denser than the uniform soup, so triangles are half its size
  // (mean edge about 0.25 * N^(-1/3)). The result has large empty regions and
  // dense, overlapping lumps: the case where the SAH beats median splits.
  constexpr int kClusters = 16;
  Random random(seed, kClusteredStream);
  std::array<Vec3f, kClusters> centres;
  std::array<float, kClusters> sigmas;
  for (int c = 0; c < kClusters; ++c) {
    centres[c] = random.in_box(Vec3f(0.15f), Vec3f(0.85f));
    sigmas[c] = random.uniform(0.02f, 0.08f);
  }

  const float size = 0.375f * spacing(count);
  TriangleMesh mesh;
  reserve(mesh, count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t c = random.below(kClusters);
    Vec3f centroid;
    do {
      const double dx = random.normal();
      const double dy = random.normal();
      const double dz = random.normal();
      centroid = {float(centres[c].x + sigmas[c] * dx), float(centres[c].y + sigmas[c] * dy),
                  float(centres[c].z + sigmas[c] * dz)};
    } while (!inside_unit_cube(centroid));
    add_triangle(mesh, random, centroid, size);
  }
  return mesh;
}

bool is_scene_spec(const std::string& spec) {
  const std::string_view text(spec);
  return text.starts_with(kUniformPrefix) || text.starts_with(kClusteredPrefix) ||
         is_procedural_mesh_spec(spec) || is_subdivided_mesh_spec(spec);
}

TriangleMesh load_mesh(const std::string& spec_or_path) {
  if (is_procedural_mesh_spec(spec_or_path)) return procedural_mesh(spec_or_path);
  if (is_subdivided_mesh_spec(spec_or_path)) return subdivided_mesh(spec_or_path);
  if (!is_scene_spec(spec_or_path)) return io::import_mesh(spec_or_path);
  const SceneSpec spec = parse_spec(spec_or_path);
  switch (spec.kind) {
    case SceneSpec::Kind::uniform: return uniform_triangles(spec.count, spec.seed);
    case SceneSpec::Kind::clustered: return clustered_triangles(spec.count, spec.seed);
  }
  return {};
}

}  // namespace rtaccel::gen
