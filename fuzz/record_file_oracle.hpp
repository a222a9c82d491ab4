// The .rays/.hits readers against the format itself (docs/file-formats.md),
// decided here independently of ray_files.cpp: a file is valid exactly when
// it has the magic, one of the kind's versions, and a count that matches its
// length at that version's record size. The reader must accept exactly the
// valid files and return their records bit for bit (a record shorter than the
// in-memory one, as a .hits version 1 record, leaves the rest all 0xFF bytes:
// geom = inst = 0xFFFFFFFF); it must reject every other file with a proper
// IoError. An accepted file written back by the version's writer must be the
// same bytes.
#pragma once

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "io_error_check.hpp"
#include "rtaccel/io/io_error.hpp"
#include "scratch_file.hpp"

namespace rtaccel::fuzz {

// Records compare as raw bytes, which is the file's order only here.
static_assert(std::endian::native == std::endian::little, "the oracle assumes a little-endian host");

inline std::uint64_t load_le(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

// One version of a record file: its number and the bytes of one record.
struct RecordVersion {
  std::uint32_t version;
  std::size_t record_bytes;
};

// The version the file is valid at, or nullptr when it is invalid.
inline const RecordVersion* valid_record_version(const std::uint8_t* data, std::size_t size, const char* magic,
                                                 std::span<const RecordVersion> versions) {
  if (size < 16 || std::memcmp(data, magic, 4) != 0) return nullptr;
  const std::uint64_t version = load_le(data + 4, 4);
  const std::size_t body = size - 16;
  for (const RecordVersion& candidate : versions)
    if (candidate.version == version)
      return body % candidate.record_bytes == 0 && load_le(data + 8, 8) == body / candidate.record_bytes ? &candidate
                                                                                                          : nullptr;
  return nullptr;
}

[[noreturn]] inline void reader_disagrees(const char* what, const std::string& detail) {
  std::fprintf(stderr, "record-file oracle: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::abort();
}

// write(file, records, version) writes the records at that version.
template <class Record, class Read, class Write>
void check_record_reader(const std::uint8_t* data, std::size_t size, const char* magic, const std::string& extension,
                         std::span<const RecordVersion> versions, Read read, Write write) {
  const RecordVersion* format = valid_record_version(data, size, magic, versions);
  const bool valid = format != nullptr;
  const auto file = write_scratch_file("input" + extension, data, size);
  std::vector<Record> records;
  try {
    records = read(file);
  } catch (const io::IoError& error) {
    check_io_error(error, file);
    if (valid) reader_disagrees("a valid file was rejected", error.what());
    return;
  }
  if (!valid) reader_disagrees("an invalid file was accepted", std::to_string(records.size()) + " records");
  const std::size_t stored = format->record_bytes;
  if (records.size() * stored != size - 16) reader_disagrees("the record count differs from the file's", "");
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto* record = reinterpret_cast<const std::uint8_t*>(&records[i]);
    if (std::memcmp(record, data + 16 + i * stored, stored) != 0)
      reader_disagrees("the records differ from the file's bytes", "record " + std::to_string(i));
    for (std::size_t byte = stored; byte < sizeof(Record); ++byte)
      if (record[byte] != 0xFF)
        reader_disagrees("a field the file's version lacks is not all 0xFF bytes", "record " + std::to_string(i));
  }

  const auto copy = scratch_path("written" + extension);
  write(copy, records, format->version);
  const std::string written = read_whole_file(copy);
  if (written.size() != size || std::memcmp(written.data(), data, size) != 0)
    reader_disagrees("writing the records back gives different bytes", std::to_string(written.size()) + " bytes");
}

}  // namespace rtaccel::fuzz
