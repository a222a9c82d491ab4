// .rays and .hits files: a 16-byte header (4-byte magic, uint32 version,
// uint64 count) followed by `count` fixed-size records, all little-endian.
// The format is specified in docs/file-formats.md.
//
// Readers validate everything the header claims against the file's actual
// size before allocating, then read the body straight into the vector.
#include "rtaccel/io/ray_files.hpp"

#include "detail/file_access.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rtaccel::io {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kHeaderSize = 16;

// What distinguishes the file kinds: .rays version 1, .hits version 1 (a
// mesh's hits, 16-byte records) and version 2 (a scene's, 24 bytes: the
// in-memory Hit as it is).
struct FileKind {
  const char* magic;  // 4 characters
  const char* records;  // plural noun used in messages
  std::uint32_t version;
  std::size_t record_size;
};
constexpr FileKind kRays{"RAYS", "rays", 1, sizeof(Ray)};
constexpr FileKind kHits{"HITS", "hits", 1, 16};
constexpr FileKind kSceneHits{"HITS", "hits", 2, sizeof(Hit)};

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559,
              "the record layout assumes IEEE-754 binary32 floats");

std::uint32_t load_u32_le(const unsigned char* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

std::uint64_t load_u64_le(const unsigned char* p) {
  return std::uint64_t{load_u32_le(p)} | std::uint64_t{load_u32_le(p + 4)} << 32;
}

void store_u32_le(unsigned char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}

void store_u64_le(unsigned char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}

// Every field of Ray and Hit is 4 bytes wide, so converting between host and
// file order is a byte swap of each 4-byte word (a no-op on little-endian hosts).
void swap_words_if_big_endian([[maybe_unused]] void* data, [[maybe_unused]] std::size_t bytes) {
  if constexpr (std::endian::native == std::endian::big) {
    auto* p = static_cast<unsigned char*>(data);
    for (std::size_t i = 0; i + 4 <= bytes; i += 4) {
      std::swap(p[i], p[i + 3]);
      std::swap(p[i + 1], p[i + 2]);
    }
  }
}

// The magic as found in the file, printable: "RAYS", or "\x00\x01.." escapes.
std::string describe_magic(const unsigned char* m) {
  std::string out = "\"";
  for (int i = 0; i < 4; ++i) {
    const unsigned char c = m[i];
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      out += static_cast<char>(c);
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out + "\"";
}

struct Header {
  std::uint64_t count;
  const FileKind* kind;
};

// Checks the header against the file size; `kinds` are the versions the
// caller reads, all of one magic.
Header read_header(const fs::path& file, std::ifstream& in, std::uint64_t file_size,
                   std::initializer_list<const FileKind*> kinds) {
  const FileKind& first = **kinds.begin();
  if (file_size == 0)
    throw IoError(file, std::string("empty file: expected a 16-byte .") + first.records + " header");
  if (file_size < kHeaderSize)
    throw IoError(file, "truncated header: the file has " + std::to_string(file_size) +
                            " bytes, fewer than the 16-byte header");

  std::array<unsigned char, kHeaderSize> header{};
  in.read(reinterpret_cast<char*>(header.data()), kHeaderSize);
  if (in.gcount() != static_cast<std::streamsize>(kHeaderSize))
    throw IoError(file, "read error in the header");

  if (std::memcmp(header.data(), first.magic, 4) != 0) {
    std::string problem = "not a ." + std::string(first.records) + " file: magic is " +
                          describe_magic(header.data()) + ", expected \"" + first.magic + "\"";
    const FileKind& other = (&first == &kRays) ? kHits : kRays;
    if (std::memcmp(header.data(), other.magic, 4) == 0)
      problem += " (this is a ." + std::string(other.records) + " file)";
    throw IoError(file, problem);
  }

  const std::uint32_t version = load_u32_le(header.data() + 4);
  const FileKind* found = nullptr;
  std::string known;
  for (const FileKind* candidate : kinds) {
    if (candidate->version == version) found = candidate;
    known += (known.empty() ? "" : " and ") + std::to_string(candidate->version);
  }
  if (found == nullptr)
    throw IoError(file, "unsupported version " + std::to_string(version) + " (this reader knows version " + known +
                            ")");
  const FileKind& kind = *found;

  const std::uint64_t count = load_u64_le(header.data() + 8);
  const std::uint64_t max_count =
      (std::numeric_limits<std::uint64_t>::max() - kHeaderSize) / kind.record_size;
  if (count > max_count)
    throw IoError(file, "corrupt header: it says " + std::to_string(count) + " " + kind.records + ", but " +
                            std::to_string(count) + " * " + std::to_string(kind.record_size) +
                            " bytes overflows a 64-bit size (the file has " + std::to_string(file_size) +
                            " bytes)");

  const std::uint64_t expected = kHeaderSize + count * kind.record_size;
  if (file_size != expected) {
    const char* what = file_size < expected ? "truncated" : "trailing data";
    throw IoError(file, std::string(what) + ": header says " + std::to_string(count) + " " + kind.records +
                            " (" + std::to_string(expected) + " bytes) but the file has " +
                            std::to_string(file_size) + " bytes");
  }
  return {count, found};
}

// Reads records of kind.record_size bytes (at most sizeof(Record)) into
// Records whose remaining fields keep their defaults.
template <class Record>
std::vector<Record> read_records(const fs::path& file, std::initializer_list<const FileKind*> kinds) {
  static_assert(sizeof(Record) % 4 == 0);
  std::ifstream in;
  const std::uint64_t file_size = detail::open_regular_file(file, in);
  const auto [count, found] = read_header(file, in, file_size, kinds);
  const FileKind& kind = *found;

  // count * record_size is now known to equal the bytes present in the file.
  const std::uint64_t bytes = count * kind.record_size;
  if (count > std::vector<Record>().max_size() ||
      bytes > static_cast<std::uint64_t>(std::numeric_limits<std::streamsize>::max()))
    throw IoError(file, "too large for this machine: " + std::to_string(count) + " " + kind.records);

  std::vector<Record> records(static_cast<std::size_t>(count));
  if (bytes > 0 && kind.record_size != sizeof(Record)) {
    // Shorter records: read a chunk at a time, then spread it out.
    std::vector<unsigned char> chunk(4096 * kind.record_size);
    for (std::size_t i = 0; i < records.size(); i += 4096) {
      const std::size_t n = std::min<std::size_t>(4096, records.size() - i);
      in.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(n * kind.record_size));
      if (static_cast<std::size_t>(in.gcount()) != n * kind.record_size)
        throw IoError(file, "read error (did the file change while reading?)");
      swap_words_if_big_endian(chunk.data(), n * kind.record_size);
      for (std::size_t j = 0; j < n; ++j)
        std::memcpy(&records[i + j], chunk.data() + j * kind.record_size, kind.record_size);
    }
  } else if (bytes > 0) {
    in.read(reinterpret_cast<char*>(records.data()), static_cast<std::streamsize>(bytes));
    if (static_cast<std::uint64_t>(in.gcount()) != bytes)
      throw IoError(file, "read error: got " + std::to_string(kHeaderSize + in.gcount()) + " of " +
                              std::to_string(file_size) + " bytes (did the file change while reading?)");
    swap_words_if_big_endian(records.data(), static_cast<std::size_t>(bytes));
  }
  return records;
}

// Writes the first kind.record_size bytes of each record.
template <class Record>
void write_records(const fs::path& file, std::span<const Record> records, const FileKind& kind) {
  static_assert(sizeof(Record) % 4 == 0);
  std::ofstream out = detail::open_for_writing(file);

  std::array<unsigned char, kHeaderSize> header{};
  std::memcpy(header.data(), kind.magic, 4);
  store_u32_le(header.data() + 4, kind.version);
  store_u64_le(header.data() + 8, records.size());
  out.write(reinterpret_cast<const char*>(header.data()), kHeaderSize);

  if (kind.record_size != sizeof(Record) || std::endian::native != std::endian::little) {
    std::vector<unsigned char> chunk(4096 * kind.record_size);
    for (std::size_t i = 0; i < records.size() && out; i += 4096) {
      const std::size_t n = std::min<std::size_t>(4096, records.size() - i);
      for (std::size_t j = 0; j < n; ++j)
        std::memcpy(chunk.data() + j * kind.record_size, &records[i + j], kind.record_size);
      swap_words_if_big_endian(chunk.data(), n * kind.record_size);
      out.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(n * kind.record_size));
    }
  } else {
    if (!records.empty())
      out.write(reinterpret_cast<const char*>(records.data()),
                static_cast<std::streamsize>(records.size_bytes()));
  }

  detail::finish_writing(file, out);
}

}  // namespace

std::vector<Ray> read_rays(const std::filesystem::path& file) { return read_records<Ray>(file, {&kRays}); }

void write_rays(const std::filesystem::path& file, std::span<const Ray> rays) {
  write_records<Ray>(file, rays, kRays);
}

std::vector<Hit> read_hits(const std::filesystem::path& file) {
  return read_records<Hit>(file, {&kHits, &kSceneHits});
}

void write_hits(const std::filesystem::path& file, std::span<const Hit> hits) {
  write_records<Hit>(file, hits, kHits);
}

void write_scene_hits(const std::filesystem::path& file, std::span<const Hit> hits) {
  write_records<Hit>(file, hits, kSceneHits);
}

}  // namespace rtaccel::io
