// Midpoint subdivision behind the "subdivided:LEVELS:FILE" spec.
//
// Each level looks every edge up in an open-addressing hash table keyed by
// the sorted vertex pair, so an edge shared by two triangles gets one
// midpoint vertex, created by whichever triangle reaches it first. The
// table is sized once per level for the worst case (every edge distinct, as
// in a triangle soup) at a load factor of at most 3/4, so it never grows.
#include "rtaccel/gen/subdivided_mesh.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "random.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::gen {
namespace {

constexpr std::string_view kSubdividedPrefix = "subdivided:";

[[noreturn]] void bad_spec(const std::string& spec, const std::string& problem) {
  throw std::invalid_argument("bad scene spec \"" + spec + "\": " + problem +
                              " (expected subdivided:LEVELS:FILE, LEVELS from 0 to " +
                              std::to_string(kMaxSubdivisionLevels) + ")");
}

// True when triangles * 4^levels would exceed kMaxSubdividedTriangles
// (levels <= kMaxSubdivisionLevels; no multiplication, so no overflow).
bool exceeds_limit(std::size_t triangles, unsigned levels) {
  return triangles > (kMaxSubdividedTriangles >> (2 * levels));
}

// Midpoint vertex of each edge, keyed by (min << 32) | max with min < max.
class EdgeTable {
 public:
  explicit EdgeTable(std::size_t max_edges) {
    std::size_t capacity = 16;
    while (capacity < max_edges + max_edges / 3 + 1) capacity *= 2;
    slots_.assign(capacity, Slot{kEmpty, 0});
    mask_ = capacity - 1;
  }

  // The midpoint of (a, b), a != b, appending it to `positions` when new.
  std::uint32_t midpoint(std::uint32_t a, std::uint32_t b, std::vector<Vec3f>& positions) {
    const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    for (std::size_t i = std::size_t(mix_seed(key)) & mask_;; i = (i + 1) & mask_) {
      Slot& slot = slots_[i];
      if (slot.key == key) return slot.vertex;
      if (slot.key == kEmpty) {
        if (positions.size() >= std::numeric_limits<std::uint32_t>::max()) {
          throw std::invalid_argument("subdivide: the result would have more than 2^32 - 1 vertices");
        }
        slot = Slot{key, std::uint32_t(positions.size())};
        positions.push_back(positions[a] * 0.5f + positions[b] * 0.5f);
        return slot.vertex;
      }
    }
  }

 private:
  // min < max in every key, so all ones is never one.
  static constexpr std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();
  struct Slot {
    std::uint64_t key;
    std::uint32_t vertex;
  };
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

TriangleMesh subdivide_once(const TriangleMesh& mesh) {
  const std::size_t triangles = mesh.indices.size();
  TriangleMesh out;
  // A closed mesh has 3T/2 edges: that many new vertices. Reserve for that;
  // a soup (3T edges) makes the vector grow once.
  out.positions.reserve(mesh.positions.size() + triangles + triangles / 2);
  out.positions.insert(out.positions.end(), mesh.positions.begin(), mesh.positions.end());
  out.indices.reserve(4 * triangles);
  EdgeTable edges(3 * triangles);
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    return a == b ? a : edges.midpoint(a, b, out.positions);
  };
  for (const auto& [a, b, c] : mesh.indices) {
    const std::uint32_t ab = midpoint(a, b);
    const std::uint32_t bc = midpoint(b, c);
    const std::uint32_t ca = midpoint(c, a);
    out.indices.push_back({a, ab, ca});
    out.indices.push_back({ab, b, bc});
    out.indices.push_back({ca, bc, c});
    out.indices.push_back({ab, bc, ca});
  }
  return out;
}

}  // namespace

TriangleMesh subdivide(const TriangleMesh& mesh, unsigned levels) {
  if (levels > kMaxSubdivisionLevels) {
    throw std::invalid_argument("subdivide: levels must be in [0, " + std::to_string(kMaxSubdivisionLevels) +
                                "], got " + std::to_string(levels));
  }
  if (exceeds_limit(mesh.indices.size(), levels)) {
    throw std::invalid_argument("subdivide: " + std::to_string(mesh.indices.size()) + " triangles x 4^" +
                                std::to_string(levels) + " is more than the limit of " +
                                std::to_string(kMaxSubdividedTriangles) + " (2^28) triangles");
  }
  const std::size_t vertices = mesh.positions.size();
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
    for (const std::uint32_t v : mesh.indices[i]) {
      if (v >= vertices) {
        throw std::invalid_argument("subdivide: triangle " + std::to_string(i) + " has vertex index " +
                                    std::to_string(v) + ", but the mesh has only " + std::to_string(vertices) +
                                    " vertices");
      }
    }
  }
  if (levels == 0) return mesh;
  TriangleMesh result = subdivide_once(mesh);
  for (unsigned level = 1; level < levels; ++level) result = subdivide_once(result);
  return result;
}

bool is_subdivided_mesh_spec(const std::string& spec) {
  return std::string_view(spec).starts_with(kSubdividedPrefix);
}

SubdividedMeshSpec parse_subdivided_mesh_spec(const std::string& spec) {
  if (!is_subdivided_mesh_spec(spec)) bad_spec(spec, "unknown scene kind");
  const std::string_view rest = std::string_view(spec).substr(kSubdividedPrefix.size());
  const std::size_t colon = rest.find(':');
  const std::string_view levels_text = rest.substr(0, colon);
  if (levels_text.empty()) bad_spec(spec, "missing LEVELS");
  const bool digits = std::all_of(levels_text.begin(), levels_text.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) bad_spec(spec, "LEVELS must be a decimal integer, got \"" + std::string(levels_text) + "\"");
  // Leading zeros are allowed, as in uniform:N; anything longer than a few
  // digits is out of range without converting it.
  const std::string_view trimmed = levels_text.substr(std::min(levels_text.find_first_not_of('0'), levels_text.size()));
  if (trimmed.size() > 1 || (!trimmed.empty() && unsigned(trimmed[0] - '0') > kMaxSubdivisionLevels)) {
    bad_spec(spec, "LEVELS out of range, got " + std::string(levels_text));
  }
  SubdividedMeshSpec result;
  result.levels = trimmed.empty() ? 0u : unsigned(trimmed[0] - '0');
  if (colon == std::string_view::npos) bad_spec(spec, "missing FILE");
  result.file = std::string(rest.substr(colon + 1));
  if (result.file.empty()) bad_spec(spec, "missing FILE");
  return result;
}

TriangleMesh subdivided_mesh(const std::string& spec) {
  const SubdividedMeshSpec parsed = parse_subdivided_mesh_spec(spec);
  TriangleMesh base;
  try {
    base = load_mesh(parsed.file);
  } catch (const io::IoError& error) {
    // IoError's message is "FILE: PROBLEM"; keep it and name the spec.
    const std::string message = error.what();
    const std::string prefix = error.file().string() + ": ";
    const std::string problem = message.starts_with(prefix) ? message.substr(prefix.size()) : message;
    throw io::IoError(error.file(), problem + " (the FILE of scene spec \"" + spec + "\")");
  }
  if (exceeds_limit(base.triangle_count(), parsed.levels)) {
    bad_spec(spec, parsed.file + " has " + std::to_string(base.triangle_count()) + " triangles, x 4^" +
                       std::to_string(parsed.levels) + " is more than the limit of " +
                       std::to_string(kMaxSubdividedTriangles) + " (2^28)");
  }
  return subdivide(base, parsed.levels);
}

}  // namespace rtaccel::gen
