// .rays / .hits files: exact byte layout, bitwise round trips, and every
// malformed-file error (docs/file-formats.md).
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstring>
#include <limits>
#include <vector>

#include "io_test_support.hpp"
#include "rtaccel/io/ray_files.hpp"

namespace rtaccel::io::test {
namespace {

const float kInf = std::numeric_limits<float>::infinity();

// Floats whose bits a careless reader or writer would change.
std::vector<float> awkward_floats() {
  return {0.0f,
          -0.0f,
          1.0f,
          -2.5f,
          kInf,
          -kInf,
          float_from_bits(0x7fc00000u),  // quiet NaN
          float_from_bits(0x7fc12345u),  // quiet NaN with payload
          float_from_bits(0xffa00001u),  // negative signalling NaN with payload
          float_from_bits(0x00000001u),  // smallest denormal
          float_from_bits(0x807fffffu),  // largest negative denormal
          std::numeric_limits<float>::max(),
          std::numeric_limits<float>::lowest(),
          1e-30f,
          3.14159274f};
}

std::vector<Ray> awkward_rays() {
  const std::vector<float> f = awkward_floats();
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < 40; ++i) {
    Ray r;
    r.org = {f[i % f.size()], f[(i + 1) % f.size()], f[(i + 2) % f.size()]};
    r.tmin = f[(i + 3) % f.size()];
    r.dir = {f[(i + 4) % f.size()], f[(i + 5) % f.size()], f[(i + 6) % f.size()]};
    r.tmax = f[(i + 7) % f.size()];
    rays.push_back(r);
  }
  return rays;
}

std::vector<Hit> awkward_hits() {
  const std::vector<float> f = awkward_floats();
  std::vector<Hit> hits;
  for (std::size_t i = 0; i < 40; ++i) {
    Hit h;
    h.t = f[i % f.size()];
    h.prim = i % 3 == 0 ? kInvalidPrim : static_cast<std::uint32_t>(i * 2654435761u);
    h.u = f[(i + 1) % f.size()];
    h.v = f[(i + 2) % f.size()];
    hits.push_back(h);
  }
  hits.push_back(Hit{});  // a miss as the library writes it
  return hits;
}

std::string header(const char* magic, std::uint32_t version, std::uint64_t count) {
  std::string s(magic, 4);
  put_u32(s, version);
  put_u64(s, count);
  return s;
}

TEST(RayFiles, RaysRoundTripBitwise) {
  TempDir dir;
  const auto file = dir / "awkward.rays";
  const std::vector<Ray> rays = awkward_rays();
  write_rays(file, rays);
  EXPECT_EQ(fs::file_size(file), 16u + 32u * rays.size());
  const std::vector<Ray> back = read_rays(file);
  ASSERT_EQ(back.size(), rays.size());
  EXPECT_EQ(std::memcmp(back.data(), rays.data(), rays.size() * sizeof(Ray)), 0);
}

TEST(RayFiles, HitsRoundTripBitwise) {
  TempDir dir;
  const auto file = dir / "awkward.hits";
  const std::vector<Hit> hits = awkward_hits();
  write_hits(file, hits);
  EXPECT_EQ(fs::file_size(file), 16u + 16u * hits.size());
  const std::vector<Hit> back = read_hits(file);
  ASSERT_EQ(back.size(), hits.size());
  EXPECT_EQ(std::memcmp(back.data(), hits.data(), hits.size() * sizeof(Hit)), 0);
}

// Version 2 (a scene's hits) keeps geom and inst, every bit of every field.
TEST(RayFiles, SceneHitsRoundTripBitwise) {
  TempDir dir;
  const auto file = dir / "scene.hits";
  std::vector<Hit> hits = awkward_hits();
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (!hits[i].is_hit()) continue;  // a miss keeps kInvalidId in both
    hits[i].geom = static_cast<std::uint32_t>(i * 40503u);
    hits[i].inst = i % 5 == 0 ? 0u : static_cast<std::uint32_t>(0xFFFFFFFEu - i);
  }
  write_scene_hits(file, hits);
  EXPECT_EQ(fs::file_size(file), 16u + 24u * hits.size());
  const std::vector<Hit> back = read_hits(file);
  ASSERT_EQ(back.size(), hits.size());
  EXPECT_EQ(std::memcmp(back.data(), hits.data(), hits.size() * sizeof(Hit)), 0);
}

// The version-2 record as docs/file-formats.md lays it out, byte by byte.
TEST(RayFiles, SceneHitsWriterProducesTheSpecifiedBytes) {
  TempDir dir;
  Hit hit{2.0f, 0x01020304u, 0.125f, 0.75f, 0x0a0b0c0du, 7u};
  write_scene_hits(dir / "scene.hits", std::vector<Hit>{hit, Hit{}});
  std::string expected = header("HITS", 2, 2);
  put_f32(expected, 2.0f);
  put_u32(expected, 0x01020304u);
  put_f32(expected, 0.125f);
  put_f32(expected, 0.75f);
  put_u32(expected, 0x0a0b0c0du);
  put_u32(expected, 7u);
  put_f32(expected, kInf);  // a miss: prim, geom and inst all 0xFFFFFFFF
  put_u32(expected, 0xFFFFFFFFu);
  put_f32(expected, 0.0f);
  put_f32(expected, 0.0f);
  put_u32(expected, 0xFFFFFFFFu);
  put_u32(expected, 0xFFFFFFFFu);
  EXPECT_EQ(read_bytes(dir / "scene.hits"), expected);

  // A version-1 file of the same hits reads back with geom and inst unknown.
  write_hits(dir / "mesh.hits", std::vector<Hit>{hit});
  const std::vector<Hit> v1 = read_hits(dir / "mesh.hits");
  ASSERT_EQ(v1.size(), 1u);
  EXPECT_EQ(v1[0].prim, hit.prim);
  EXPECT_EQ(v1[0].geom, kInvalidId);
  EXPECT_EQ(v1[0].inst, kInvalidId);
}

TEST(RayFiles, ZeroCountFilesRoundTrip) {
  TempDir dir;
  write_rays(dir / "none.rays", {});
  write_hits(dir / "none.hits", {});
  EXPECT_EQ(read_bytes(dir / "none.rays"), header("RAYS", 1, 0));
  EXPECT_EQ(read_bytes(dir / "none.hits"), header("HITS", 1, 0));
  EXPECT_TRUE(read_rays(dir / "none.rays").empty());
  EXPECT_TRUE(read_hits(dir / "none.hits").empty());
}

TEST(RayFiles, WriterProducesTheSpecifiedBytes) {
  TempDir dir;
  Ray ray;
  ray.org = {1.0f, -2.0f, 0.5f};
  ray.tmin = 0.25f;
  ray.dir = {0.0f, 0.0f, -1.0f};
  ray.tmax = kInf;
  write_rays(dir / "one.rays", std::vector<Ray>{ray});
  std::string expected = header("RAYS", 1, 1);
  for (float f : {1.0f, -2.0f, 0.5f, 0.25f, 0.0f, 0.0f, -1.0f, kInf}) put_f32(expected, f);
  EXPECT_EQ(read_bytes(dir / "one.rays"), expected);

  Hit hit{2.0f, 0x01020304u, 0.125f, 0.75f};
  write_hits(dir / "one.hits", std::vector<Hit>{hit, Hit{}});
  std::string expected_hits = header("HITS", 1, 2);
  put_f32(expected_hits, 2.0f);
  put_u32(expected_hits, 0x01020304u);
  put_f32(expected_hits, 0.125f);
  put_f32(expected_hits, 0.75f);
  put_f32(expected_hits, kInf);  // a miss: t = +inf, prim = 0xFFFFFFFF, u = v = 0
  put_u32(expected_hits, 0xFFFFFFFFu);
  put_f32(expected_hits, 0.0f);
  put_f32(expected_hits, 0.0f);
  EXPECT_EQ(read_bytes(dir / "one.hits"), expected_hits);
}

TEST(RayFiles, ReaderDecodesHandMadeFiles) {
  TempDir dir;
  std::string rays = header("RAYS", 1, 2);
  for (int i = 0; i < 16; ++i) put_f32(rays, static_cast<float>(i) - 3.5f);
  write_bytes(dir / "hand.rays", rays);
  const std::vector<Ray> r = read_rays(dir / "hand.rays");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].org, Vec3f(-3.5f, -2.5f, -1.5f));
  EXPECT_EQ(r[0].tmin, -0.5f);
  EXPECT_EQ(r[0].dir, Vec3f(0.5f, 1.5f, 2.5f));
  EXPECT_EQ(r[0].tmax, 3.5f);
  EXPECT_EQ(r[1].org, Vec3f(4.5f, 5.5f, 6.5f));
  EXPECT_EQ(r[1].tmax, 11.5f);

  std::string hits = header("HITS", 1, 1);
  put_f32(hits, 7.0f);
  put_u32(hits, 42u);
  put_f32(hits, 0.25f);
  put_f32(hits, 0.5f);
  write_bytes(dir / "hand.hits", hits);
  const std::vector<Hit> h = read_hits(dir / "hand.hits");
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].t, 7.0f);
  EXPECT_EQ(h[0].prim, 42u);
  EXPECT_EQ(h[0].u, 0.25f);
  EXPECT_EQ(h[0].v, 0.5f);
}

TEST(RayFiles, MissingFile) {
  TempDir dir;
  const auto file = dir / "missing.rays";
  expect_io_error([&] { read_rays(file); }, file, {"no such file"});
  expect_io_error([&] { read_hits(dir / "missing.hits"); }, dir / "missing.hits", {"no such file"});
}

TEST(RayFiles, Directory) {
  TempDir dir;
  fs::create_directory(dir / "sub.rays");
  expect_io_error([&] { read_rays(dir / "sub.rays"); }, dir / "sub.rays", {"directory"});
}

TEST(RayFiles, NotARegularFile) {
  TempDir dir;
  const auto fifo = dir / "pipe.rays";
  if (::mkfifo(fifo.c_str(), 0600) != 0) GTEST_SKIP() << "mkfifo not available";
  // Must be refused without opening (opening a FIFO for reading blocks).
  expect_io_error([&] { read_rays(fifo); }, fifo, {"not a regular file"});
}

TEST(RayFiles, Unreadable) {
  TempDir dir;
  const auto file = dir / "secret.rays";
  write_rays(file, awkward_rays());
  fs::permissions(file, fs::perms::none);
  if (std::ifstream(file).is_open()) GTEST_SKIP() << "running with permission to read any file (root?)";
  expect_io_error([&] { read_rays(file); }, file, {"cannot open"});
}

TEST(RayFiles, EmptyFile) {
  TempDir dir;
  write_bytes(dir / "empty.rays", "");
  expect_io_error([&] { read_rays(dir / "empty.rays"); }, dir / "empty.rays", {"empty"});
  write_bytes(dir / "empty.hits", "");
  expect_io_error([&] { read_hits(dir / "empty.hits"); }, dir / "empty.hits", {"empty"});
}

TEST(RayFiles, TruncatedHeader) {
  TempDir dir;
  const auto file = dir / "short.rays";
  write_bytes(file, header("RAYS", 1, 5).substr(0, 10));
  expect_io_error([&] { read_rays(file); }, file, {"truncated", "10 bytes", "16-byte header"});
}

TEST(RayFiles, WrongMagic) {
  TempDir dir;
  const auto file = dir / "bad.rays";
  write_bytes(file, header("RAYX", 1, 0));
  expect_io_error([&] { read_rays(file); }, file, {"magic", "\"RAYX\"", "\"RAYS\""});

  std::string binary = header("RAYS", 1, 0);
  binary[0] = '\0';
  binary[1] = '\xff';
  write_bytes(file, binary);
  expect_io_error([&] { read_rays(file); }, file, {"magic", "\\x00\\xff"});

  // A .hits file given where rays are expected, and the other way round.
  write_hits(dir / "h.hits", awkward_hits());
  expect_io_error([&] { read_rays(dir / "h.hits"); }, dir / "h.hits", {"\"HITS\"", "this is a .hits file"});
  write_rays(dir / "r.rays", awkward_rays());
  expect_io_error([&] { read_hits(dir / "r.rays"); }, dir / "r.rays", {"\"RAYS\"", "this is a .rays file"});
}

TEST(RayFiles, WrongVersion) {
  TempDir dir;
  const auto file = dir / "v2.rays";
  write_bytes(file, header("RAYS", 2, 0));
  expect_io_error([&] { read_rays(file); }, file, {"version 2"});
  write_bytes(dir / "v0.hits", header("HITS", 0, 0));
  expect_io_error([&] { read_hits(dir / "v0.hits"); }, dir / "v0.hits", {"version 0"});
}

TEST(RayFiles, CountTooLargeForTheFileDoesNotAllocate) {
  // Under AddressSanitizer an attempt to allocate what the header claims
  // would abort the test.
  TempDir dir;
  const auto file = dir / "liar.rays";
  std::string bytes = header("RAYS", 1, std::uint64_t{1} << 40);
  bytes += std::string(32, '\0');  // one record: 48 bytes in all
  write_bytes(file, bytes);
  expect_io_error([&] { read_rays(file); }, file,
                  {"truncated", "1099511627776 rays", "35184372088848 bytes", "48 bytes"});

  // 2^60 records: the byte size does not even fit 64 bits for either kind.
  std::string huge = header("RAYS", 1, std::uint64_t{1} << 60) + std::string(32, '\0');
  write_bytes(file, huge);
  expect_io_error([&] { read_rays(file); }, file, {"1152921504606846976 rays", "overflows"});
  std::string huge_hits = header("HITS", 1, std::uint64_t{1} << 60) + std::string(32, '\0');
  write_bytes(dir / "liar.hits", huge_hits);
  expect_io_error([&] { read_hits(dir / "liar.hits"); }, dir / "liar.hits", {"1152921504606846976 hits", "overflows"});

  // Large enough to pass the overflow check, far beyond the file.
  std::string hits = header("HITS", 1, (std::uint64_t{1} << 59) + 1) + std::string(16, '\0');
  write_bytes(dir / "liar2.hits", hits);
  expect_io_error([&] { read_hits(dir / "liar2.hits"); }, dir / "liar2.hits", {"truncated", "32 bytes"});
}

TEST(RayFiles, CountTimesRecordSizeOverflow) {
  TempDir dir;
  const auto file = dir / "overflow.rays";
  // 2^63 * 32 wraps to 0 in 64 bits: a reader that multiplies blindly would
  // expect a 16-byte file and accept this one.
  write_bytes(file, header("RAYS", 1, std::uint64_t{1} << 63));
  expect_io_error([&] { read_rays(file); }, file, {"9223372036854775808 rays", "overflows"});
  write_bytes(dir / "overflow.hits", header("HITS", 1, std::uint64_t{1} << 63));
  expect_io_error([&] { read_hits(dir / "overflow.hits"); }, dir / "overflow.hits", {"overflows"});
  write_bytes(dir / "max.hits", header("HITS", 1, std::numeric_limits<std::uint64_t>::max()));
  expect_io_error([&] { read_hits(dir / "max.hits"); }, dir / "max.hits", {"overflows"});
}

TEST(RayFiles, TruncatedBody) {
  TempDir dir;
  const auto file = dir / "cut.rays";
  write_rays(file, awkward_rays());
  std::string bytes = read_bytes(file);
  bytes.resize(bytes.size() - 5);
  write_bytes(file, bytes);
  expect_io_error([&] { read_rays(file); }, file,
                  {"truncated", "40 rays", "1296 bytes", std::to_string(bytes.size()) + " bytes"});
}

TEST(RayFiles, TrailingBytes) {
  TempDir dir;
  const auto file = dir / "extra.hits";
  write_hits(file, awkward_hits());
  std::string bytes = read_bytes(file) + "x";
  write_bytes(file, bytes);
  expect_io_error([&] { read_hits(file); }, file, {"trailing data", "41 hits", "672 bytes", "673 bytes"});
}

TEST(RayFiles, WriteIntoMissingDirectory) {
  TempDir dir;
  const auto file = dir / "no" / "such" / "dir" / "out.rays";
  expect_io_error([&] { write_rays(file, awkward_rays()); }, file, {"does not exist"});
  expect_io_error([&] { write_hits(dir / "nope" / "out.hits", awkward_hits()); }, dir / "nope" / "out.hits",
                  {"does not exist"});
}

TEST(RayFiles, WriteOntoADirectory) {
  TempDir dir;
  fs::create_directory(dir / "taken.rays");
  expect_io_error([&] { write_rays(dir / "taken.rays", awkward_rays()); }, dir / "taken.rays", {"cannot open"});
}

TEST(RayFiles, WriteToAFullDevice) {
  const fs::path full = "/dev/full";
  if (!fs::exists(full)) GTEST_SKIP() << "/dev/full not available";
  expect_io_error([&] { write_rays(full, awkward_rays()); }, full, {"write failed"});
}

}  // namespace
}  // namespace rtaccel::io::test
