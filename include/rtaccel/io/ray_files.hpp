// .rays and .hits files (docs/file-formats.md). Readers check magic, version
// and that the file size equals the header's count times the record size
// before allocating anything.
#pragma once

#include <filesystem>
#include <span>
#include <vector>

#include "rtaccel/geometry.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::io {

std::vector<Ray> read_rays(const std::filesystem::path& file);
void write_rays(const std::filesystem::path& file, std::span<const Ray> rays);

std::vector<Hit> read_hits(const std::filesystem::path& file);
void write_hits(const std::filesystem::path& file, std::span<const Hit> hits);

}  // namespace rtaccel::io
