// Uncompressed true-colour TGA files, the format Embree's tutorials write with
// `-o out.tga`. Only what the compatibility checks need: read an image into
// 8-bit RGB rows (top row first), and write one back (the difference picture).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace rtaccel_compat {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3, top row first

  std::uint8_t channel(int x, int y, int c) const {
    return rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3 +
               static_cast<std::size_t>(c)];
  }
};

// Throws std::runtime_error naming the file and what is wrong with it: a
// truncated file or another TGA variant (colour-mapped, RLE, 16-bit) is an
// error, never a silently wrong picture.
RgbImage read_tga(const std::filesystem::path& file);

// Writes uncompressed 24-bit, top-left origin (as Embree's writer does).
void write_tga(const RgbImage& image, const std::filesystem::path& file);

}  // namespace rtaccel_compat
