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

// Reads version 1 (a mesh's hits: geom and inst are kInvalidId) and
// version 2 (a scene's).
std::vector<Hit> read_hits(const std::filesystem::path& file);
// Version 1: t, prim, u, v of each hit (a single mesh's answer).
void write_hits(const std::filesystem::path& file, std::span<const Hit> hits);
// Version 2: also geom and inst (a scene's answer).
void write_scene_hits(const std::filesystem::path& file, std::span<const Hit> hits);

}  // namespace rtaccel::io
