// fuzz_hits_reader: read_hits on arbitrary bytes (record_file_oracle.hpp).
#include <cstddef>
#include <cstdint>

#include "record_file_oracle.hpp"
#include "rtaccel/io/ray_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Version 1: a mesh's hits {t, prim, u, v}; version 2: a scene's, with geom and inst.
  static constexpr rtaccel::fuzz::RecordVersion kVersions[] = {{1, 16}, {2, 24}};
  rtaccel::fuzz::check_record_reader<rtaccel::Hit>(
      data, size, "HITS", ".hits", kVersions, [](const auto& file) { return rtaccel::io::read_hits(file); },
      [](const auto& file, const auto& hits, std::uint32_t version) {
        if (version == 1)
          rtaccel::io::write_hits(file, hits);
        else
          rtaccel::io::write_scene_hits(file, hits);
      });
  return 0;
}
