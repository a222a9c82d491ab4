// fuzz_hits_reader: read_hits on arbitrary bytes (record_file_oracle.hpp).
#include <cstddef>
#include <cstdint>

#include "record_file_oracle.hpp"
#include "rtaccel/io/ray_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rtaccel::fuzz::check_record_reader<rtaccel::Hit>(
      data, size, "HITS", ".hits", [](const auto& file) { return rtaccel::io::read_hits(file); },
      [](const auto& file, const auto& hits) { rtaccel::io::write_hits(file, hits); });
  return 0;
}
