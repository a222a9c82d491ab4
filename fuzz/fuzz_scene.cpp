#include "fuzz_scene.hpp"

#include <array>
#include <bit>
#include <limits>

namespace rtaccel::fuzz {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kMax = std::numeric_limits<float>::max();

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool at_end() const { return pos_ >= bytes_.size(); }
  std::uint8_t u8() { return pos_ < bytes_.size() ? bytes_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | u8() << 8); }
  float f32() {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits |= std::uint32_t{u8()} << (8 * i);
    return std::bit_cast<float>(bits);
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

class CoordinateDecoder {
 public:
  CoordinateDecoder(ByteReader& in, std::uint8_t encoding) : in_(in), mode_(encoding & 3) {
    if (mode_ >= 2) parameter_ = in_.f32();
  }

  float next() {
    if (mode_ == 1) return in_.f32();
    const float lattice = from_lattice(static_cast<std::int8_t>(in_.u8()));
    return mode_ == 2 ? lattice * parameter_ : mode_ == 3 ? lattice + parameter_ : lattice;
  }
  Vec3f vec() {
    const float x = next(), y = next();
    return {x, y, next()};
  }

 private:
  static float from_lattice(std::int8_t s) {
    static constexpr std::array<float, 8> kSpecial = {
        kNaN, kInf, -kInf, kMax, -kMax, std::numeric_limits<float>::denorm_min(), 1e-30f, 1e30f};
    if (s < -120) return kSpecial[static_cast<std::size_t>(s + 128)];
    return static_cast<float>(s) * 0.25f;
  }

  ByteReader& in_;
  int mode_;
  float parameter_ = 1.0f;
};

void decode_options(std::uint8_t options, std::uint8_t encoding, BuildOptions& out) {
  out.threads = 1;
  out.triangle_test = (options & 1) ? TriangleTest::moller_trumbore : TriangleTest::watertight;
  static constexpr std::array<std::size_t, 4> kCells = {std::size_t{1} << 24, 1, 8, 64};
  out.grid_max_cells = kCells[(options >> 1) & 3];
  static constexpr std::array<unsigned, 4> kBins = {16, 2, 3, 64};
  out.sah_bins = kBins[(options >> 3) & 3];
  static constexpr std::array<unsigned, 4> kMedianLeaf = {4, 1, 2, 16};
  static constexpr std::array<unsigned, 4> kSahLeaf = {8, 1, 2, 16};
  out.max_leaf_size = kMedianLeaf[(options >> 5) & 3];
  out.sah_max_leaf_size = kSahLeaf[(options >> 5) & 3];
  out.max_depth = (options & 0x80) ? 3 : 64;
  static constexpr std::array<float, 4> kLambda = {4.0f, 0.25f, 32.0f, 1000.0f};
  out.grid_lambda = kLambda[(encoding >> 2) & 3];
  out.wide_builder = (encoding & 0x10) ? "morton" : "sah";
}

float decode_t(int selector, ByteReader& in, bool is_tmax) {
  static constexpr std::array<float, 7> kTmin = {0.0f, 0.0f, 1e-4f, -kInf, -1.0f, kNaN, 0.5f};
  static constexpr std::array<float, 7> kTmax = {kInf, kInf, 1.0f, kMax, 0.0f, kNaN, 1e-4f};
  if (selector == 7) return in.f32();
  return (is_tmax ? kTmax : kTmin)[static_cast<std::size_t>(selector)];
}

// A byte as a weight in [0, 1], hitting 0, 1/2 and 1 exactly.
float unit_weight(std::uint8_t b) { return b == 128 ? 0.5f : static_cast<float>(b) / 255.0f; }

Vec3f vertex_or_origin(const TriangleMesh& mesh, std::uint32_t index) {
  return index < mesh.positions.size() ? mesh.positions[index] : Vec3f{};
}

Ray decode_ray(ByteReader& in, CoordinateDecoder& coords, const TriangleMesh& mesh) {
  const std::uint8_t mode = in.u8();
  Ray ray;
  ray.org = coords.vec();
  switch (mode & 3) {
    case 0:
      ray.dir = coords.vec();
      break;
    case 1: {
      const std::uint8_t k = in.u8();
      const float a = unit_weight(in.u8()), b = unit_weight(in.u8());
      Vec3f v0, v1, v2;
      if (!mesh.indices.empty()) {
        const auto& tri = mesh.indices[k % mesh.indices.size()];
        v0 = vertex_or_origin(mesh, tri[0]);
        v1 = vertex_or_origin(mesh, tri[1]);
        v2 = vertex_or_origin(mesh, tri[2]);
      }
      ray.dir = (v0 + (v1 - v0) * a + (v2 - v0) * b) - ray.org;
      break;
    }
    case 2: {
      const std::uint8_t k = in.u8();
      ray.dir = (mesh.positions.empty() ? Vec3f{} : mesh.positions[k % mesh.positions.size()]) - ray.org;
      break;
    }
    default: {
      const std::uint8_t axis_sign = in.u8();
      const float zero = (axis_sign & 8) ? -0.0f : 0.0f;
      ray.dir = Vec3f{zero};
      const float length = coords.next();
      ray.dir[axis_sign % 3] = (axis_sign & 4) ? -length : length;
      break;
    }
  }
  ray.tmin = decode_t((mode >> 2) & 7, in, false);
  ray.tmax = decode_t((mode >> 5) & 7, in, true);
  return ray;
}

}  // namespace

FuzzScene decode_scene(std::span<const std::uint8_t> bytes) {
  ByteReader in(bytes);
  FuzzScene scene;
  const std::uint8_t options = in.u8();
  const std::uint8_t encoding = in.u8();
  decode_options(options, encoding, scene.options);
  CoordinateDecoder coords(in, encoding);

  const std::size_t vertex_count = in.u8();
  const std::size_t triangle_count = in.u16() % (kMaxFuzzTriangles + 1);
  scene.mesh.positions.reserve(vertex_count);
  for (std::size_t i = 0; i < vertex_count; ++i) scene.mesh.positions.push_back(coords.vec());
  scene.mesh.indices.reserve(triangle_count);
  for (std::size_t i = 0; i < triangle_count; ++i) {
    std::array<std::uint32_t, 3> tri{};
    for (std::uint32_t& index : tri) {
      const std::uint8_t b = in.u8();
      index = b == 0xFF   ? 0xFFFFFFFFu
              : b == 0xFE ? static_cast<std::uint32_t>(vertex_count)
              : vertex_count == 0 ? 0u
                                  : static_cast<std::uint32_t>(b % vertex_count);
    }
    scene.mesh.indices.push_back(tri);
  }
  while (!in.at_end() && scene.rays.size() < kMaxFuzzRays) scene.rays.push_back(decode_ray(in, coords, scene.mesh));
  return scene;
}

}  // namespace rtaccel::fuzz
