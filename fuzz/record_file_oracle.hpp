// The .rays/.hits readers against the format itself (docs/file-formats.md),
// decided here independently of ray_files.cpp: a file is valid exactly when
// it has the magic, version 1, and a count that matches its length. The
// reader must accept exactly the valid files and return their records bit
// for bit; it must reject every other file with a proper IoError. An
// accepted file written back by the matching writer must be the same bytes.
#pragma once

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

template <class Record>
bool is_valid_record_file(const std::uint8_t* data, std::size_t size, const char* magic) {
  if (size < 16 || std::memcmp(data, magic, 4) != 0 || load_le(data + 4, 4) != 1) return false;
  const std::size_t body = size - 16;
  return body % sizeof(Record) == 0 && load_le(data + 8, 8) == body / sizeof(Record);
}

[[noreturn]] inline void reader_disagrees(const char* what, const std::string& detail) {
  std::fprintf(stderr, "record-file oracle: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::abort();
}

template <class Record, class Read, class Write>
void check_record_reader(const std::uint8_t* data, std::size_t size, const char* magic, const std::string& extension,
                         Read read, Write write) {
  const bool valid = is_valid_record_file<Record>(data, size, magic);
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
  const std::size_t body = size - 16;
  if (records.size() * sizeof(Record) != body || (body > 0 && std::memcmp(records.data(), data + 16, body) != 0))
    reader_disagrees("the records differ from the file's bytes", "");

  const auto copy = scratch_path("written" + extension);
  write(copy, records);
  const std::string written = read_whole_file(copy);
  if (written.size() != size || std::memcmp(written.data(), data, size) != 0)
    reader_disagrees("writing the records back gives different bytes", std::to_string(written.size()) + " bytes");
}

}  // namespace rtaccel::fuzz
