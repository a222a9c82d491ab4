// Helpers shared by the I/O tests: a scratch directory per test, and
// writing exact bytes.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "rtaccel/geometry.hpp"
#include "rtaccel/io/io_error.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel::io::test {

namespace fs = std::filesystem;

// A fresh directory under the system temp directory, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    const std::uint64_t tag = (std::uint64_t{rd()} << 32) ^ rd();
    std::string name = "rtaccel_io_";
    if (info != nullptr) name += std::string(info->test_suite_name()) + "_" + info->name() + "_";
    for (char& c : name)
      if (c == '/') c = '_';
    name += std::to_string(tag);
    path_ = fs::temp_directory_path() / name;
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline void write_bytes(const fs::path& file, std::string_view bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << "cannot write test file " << file;
}

inline std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Little-endian encoders for building files byte by byte.
inline void put_u8(std::string& s, std::uint8_t v) { s += static_cast<char>(v); }
inline void put_u16(std::string& s, std::uint16_t v, bool big_endian = false) {
  for (int i = 0; i < 2; ++i) s += static_cast<char>(v >> (8 * (big_endian ? 1 - i : i)));
}
inline void put_u32(std::string& s, std::uint32_t v, bool big_endian = false) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>(v >> (8 * (big_endian ? 3 - i : i)));
}
inline void put_u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s += static_cast<char>(v >> (8 * i));
}
inline void put_f32(std::string& s, float f, bool big_endian = false) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(s, bits, big_endian);
}

inline float float_from_bits(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}
inline std::uint32_t bits_of(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  return bits;
}

using Corners = std::array<Vec3f, 3>;

// Each triangle as its three corner positions, in order.
inline std::vector<Corners> corners(const TriangleMesh& mesh) {
  std::vector<Corners> out;
  for (const auto& tri : mesh.indices) {
    Corners c;
    for (int k = 0; k < 3; ++k) {
      if (tri[k] >= mesh.positions.size()) {
        ADD_FAILURE() << "index " << tri[k] << " out of range";
        return out;
      }
      c[k] = mesh.positions[tri[k]];
    }
    out.push_back(c);
  }
  return out;
}

// Fan triangulation of polygons given by corner positions: the documented rule.
inline std::vector<Corners> fans(const std::vector<std::vector<Vec3f>>& polygons) {
  std::vector<Corners> out;
  for (const auto& poly : polygons)
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) out.push_back({poly[0], poly[k], poly[k + 1]});
  return out;
}

inline std::string describe(const std::vector<Corners>& tris) {
  std::ostringstream s;
  for (const auto& t : tris) {
    s << '[';
    for (const Vec3f& v : t) s << '(' << v.x << ',' << v.y << ',' << v.z << ')';
    s << "] ";
  }
  return s.str();
}

#define EXPECT_TRIANGLES(mesh, expected)                                                       \
  do {                                                                                         \
    const auto rtaccel_actual_ = ::rtaccel::io::test::corners(mesh);                           \
    const auto rtaccel_expected_ = (expected);                                                 \
    EXPECT_EQ(rtaccel_actual_, rtaccel_expected_)                                              \
        << "actual:   " << ::rtaccel::io::test::describe(rtaccel_actual_) << "\n"             \
        << "expected: " << ::rtaccel::io::test::describe(rtaccel_expected_);                   \
  } while (0)

// Runs `fn`, which must throw IoError; checks the message names the file and
// contains every one of `words`.
template <class Fn>
void expect_io_error(Fn&& fn, const fs::path& file, std::initializer_list<std::string_view> words) {
  try {
    fn();
    ADD_FAILURE() << "no IoError for " << file;
  } catch (const IoError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << "message does not name the file: " << message;
    EXPECT_EQ(e.file(), file);
    for (std::string_view w : words)
      EXPECT_NE(message.find(w), std::string::npos) << "message lacks \"" << w << "\": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "message is not one line: " << message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type for " << file << ": " << e.what();
  }
}

}  // namespace rtaccel::io::test
