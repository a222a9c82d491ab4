// OBJ export. write_obj writes coordinates in a form that both a correctly
// rounding parser and Assimp's own (not correctly rounding) float parser read
// back to the identical float, so write_obj -> import_mesh is bit-exact.
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include "detail/file_access.hpp"
#include "detail/text_scan.hpp"
#include "rtaccel/io/mesh_import.hpp"

namespace rtaccel::io {
namespace {

using detail::is_digit;
using detail::to_string;

// A model of how Assimp 5.2's float parser (fast_atoreal_move<float>) reads
// the strings format_coordinate produces: integer part, at most 15 fraction
// digits scaled in double, then a float power of ten. It is not correctly
// rounded, so the writer checks what Assimp will read back. The round-trip
// test against the real importer (tests/io) keeps this model honest.
std::optional<float> parse_like_assimp(std::string_view s) {
  static constexpr double kNegativePowers[16] = {0.0,   0.1,   0.01,  0.001, 1e-4,  1e-5,  1e-6,  1e-7,
                                                 1e-8,  1e-9,  1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15};
  std::size_t i = 0;
  auto digit_at = [&](std::size_t k) { return k < s.size() && is_digit(s[k]); };
  const bool negative = i < s.size() && s[i] == '-';
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  if (!(digit_at(i) || (i < s.size() && s[i] == '.' && digit_at(i + 1)))) return std::nullopt;

  float f = 0.0f;
  if (s[i] != '.') {
    std::uint64_t value = 0;
    while (digit_at(i)) {
      const std::uint64_t next = value * 10 + static_cast<std::uint64_t>(s[i] - '0');
      if (next / 10 != value) return std::nullopt;  // Assimp would overflow
      value = next;
      ++i;
    }
    f = static_cast<float>(value);
  }
  if (i < s.size() && s[i] == '.' && digit_at(i + 1)) {
    ++i;
    std::uint64_t value = 0;
    unsigned digits = 0;
    while (digit_at(i)) {
      value = value * 10 + static_cast<std::uint64_t>(s[i] - '0');
      ++i;
      if (++digits == 15) {
        while (digit_at(i)) ++i;
        break;
      }
    }
    double fraction = static_cast<double>(value);
    fraction *= kNegativePowers[digits];
    f += static_cast<float>(fraction);
  } else if (i < s.size() && s[i] == '.') {
    ++i;
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    const bool exponent_negative = i < s.size() && s[i] == '-';
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (!digit_at(i)) return std::nullopt;
    std::uint64_t value = 0;
    while (digit_at(i)) {
      value = value * 10 + static_cast<std::uint64_t>(s[i] - '0');
      if (value > 1000) return std::nullopt;
      ++i;
    }
    float exponent = static_cast<float>(value);
    if (exponent_negative) exponent = -exponent;
    f *= std::pow(10.0f, exponent);
  }
  if (i != s.size()) return std::nullopt;
  return negative ? -f : f;
}

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

// A form "<mantissa>e<exponent>" that Assimp's parser reads as exactly x, for
// magnitudes where no correctly rounded decimal does (below about 1e-8 or
// above about 1e18): Assimp scales the mantissa by powf(10, exponent) and
// rounds, so search the mantissas next to x / 10^exponent.
std::optional<std::string> assimp_exact_scientific(float x) {
  const float ax = std::fabs(x);
  if (!(ax > 0.0f) || !std::isfinite(ax)) return std::nullopt;
  const int e10 = static_cast<int>(std::floor(std::log10(static_cast<double>(ax))));
  for (int exponent = e10 - 18; exponent <= e10 + 1; ++exponent) {
    if (exponent < -45 || exponent > 38) continue;
    const float scale = std::pow(10.0f, static_cast<float>(exponent));
    if (!(scale > 0.0f) || !std::isfinite(scale)) continue;
    const double ideal = static_cast<double>(ax) / static_cast<double>(scale);
    if (ideal < 1e-7 || ideal > 9e18) continue;
    float m = std::nextafter(std::nextafter(std::nextafter(static_cast<float>(ideal), 0.0f), 0.0f), 0.0f);
    for (int step = 0; step < 7; ++step, m = std::nextafter(m, std::numeric_limits<float>::infinity())) {
      const float product = m * scale;
      if (!same_bits(product, ax)) continue;
      char buffer[64];
      const auto r = m == std::floor(m)
                         ? std::to_chars(buffer, buffer + sizeof buffer, static_cast<std::uint64_t>(m))
                         : std::to_chars(buffer, buffer + sizeof buffer, m, std::chars_format::fixed, 15);
      std::string text;
      if (x < 0) text += '-';
      text.append(buffer, r.ptr);
      text += 'e';
      text += std::to_string(exponent);
      const auto back = parse_like_assimp(text);
      if (back && same_bits(*back, x)) return text;
    }
  }
  return std::nullopt;
}

// True when both a correctly rounding parser and Assimp's read `text` as x.
bool reads_back_exactly(std::string_view text, float x) {
  float correct = 0.0f;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), correct);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !same_bits(correct, x)) return false;
  const auto assimp = parse_like_assimp(text);
  return assimp && same_bits(*assimp, x);
}

// The shortest text that reads back as exactly x under both parsers, trying
// the shortest round-trip form, then fixed and scientific forms with more
// digits. Where none qualifies (tiny and huge magnitudes), a form exact for
// Assimp alone; a correctly rounding parser then reads a neighbouring float.
std::string format_coordinate(float x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[64];
  auto text = [&](std::to_chars_result r) { return std::string_view(buffer, static_cast<std::size_t>(r.ptr - buffer)); };

  const std::string_view shortest = text(std::to_chars(buffer, buffer + sizeof buffer, x));
  if (reads_back_exactly(shortest, x)) return std::string(shortest);
  const std::string fallback(shortest);

  if (std::fabs(x) < 1e18f) {
    for (int precision = 0; precision <= 15; ++precision) {
      const std::string_view fixed = text(std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::fixed, precision));
      if (reads_back_exactly(fixed, x)) return std::string(fixed);
    }
  }
  for (int precision = 8; precision <= 16; ++precision) {
    const std::string_view sci =
        text(std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::scientific, precision));
    if (reads_back_exactly(sci, x)) return std::string(sci);
  }
  if (auto text_for_assimp = assimp_exact_scientific(x)) return *text_for_assimp;
  return fallback;
}

}  // namespace

void write_obj(const TriangleMesh& mesh, const std::filesystem::path& file) {
  const std::size_t vertex_count = mesh.positions.size();
  for (std::size_t t = 0; t < mesh.indices.size(); ++t)
    for (std::uint32_t v : mesh.indices[t])
      if (v >= vertex_count)
        throw IoError(file, "cannot write OBJ: triangle " + to_string(t) + " has vertex index " + to_string(v) +
                                " but the mesh has " + to_string(vertex_count) + " vertices");

  std::ofstream out = detail::open_for_writing(file);

  std::string chunk;
  chunk.reserve(1 << 16);
  auto flush_if_full = [&]() {
    if (chunk.size() >= (1 << 16) - 256) {
      out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      chunk.clear();
    }
  };
  chunk += "# written by rtaccel: ";
  chunk += std::to_string(mesh.positions.size()) + " vertices, " + std::to_string(mesh.indices.size()) + " triangles\n";
  for (const Vec3f& p : mesh.positions) {
    chunk += "v ";
    chunk += format_coordinate(p.x);
    chunk += ' ';
    chunk += format_coordinate(p.y);
    chunk += ' ';
    chunk += format_coordinate(p.z);
    chunk += '\n';
    flush_if_full();
  }
  char number[16];
  for (const auto& tri : mesh.indices) {
    chunk += 'f';
    for (std::uint32_t v : tri) {
      chunk += ' ';
      const auto r = std::to_chars(number, number + sizeof number, std::uint64_t{v} + 1);
      chunk.append(number, r.ptr);
    }
    chunk += '\n';
    flush_if_full();
  }
  out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));

  detail::finish_writing(file, out);
}

}  // namespace rtaccel::io
