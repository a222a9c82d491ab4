// fuzz_rays_reader: read_rays on arbitrary bytes (record_file_oracle.hpp).
#include <cstddef>
#include <cstdint>

#include "record_file_oracle.hpp"
#include "rtaccel/io/ray_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static constexpr rtaccel::fuzz::RecordVersion kVersions[] = {{1, 32}};
  rtaccel::fuzz::check_record_reader<rtaccel::Ray>(
      data, size, "RAYS", ".rays", kVersions, [](const auto& file) { return rtaccel::io::read_rays(file); },
      [](const auto& file, const auto& rays, std::uint32_t) { rtaccel::io::write_rays(file, rays); });
  return 0;
}
