#include "tga_image.hpp"

#include <array>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace rtaccel_compat {
namespace {

constexpr std::size_t kHeaderBytes = 18;
constexpr std::uint8_t kUncompressedTrueColour = 2;
constexpr std::uint8_t kTopLeftOriginBit = 0x20;

std::runtime_error bad_file(const std::filesystem::path& file, const std::string& why) {
  return std::runtime_error(file.string() + ": " + why);
}

unsigned little_u16(const std::vector<std::uint8_t>& bytes, std::size_t at) {
  return static_cast<unsigned>(bytes[at]) | (static_cast<unsigned>(bytes[at + 1]) << 8);
}

}  // namespace

RgbImage read_tga(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw bad_file(file, "cannot open");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kHeaderBytes) throw bad_file(file, "shorter than a TGA header");

  const std::size_t id_length = bytes[0];
  const std::uint8_t colour_map_type = bytes[1];
  const std::uint8_t image_type = bytes[2];
  const int bits_per_pixel = bytes[16];
  const std::uint8_t descriptor = bytes[17];
  if (colour_map_type != 0 || image_type != kUncompressedTrueColour)
    throw bad_file(file, "not an uncompressed true-colour TGA (type " + std::to_string(image_type) + ")");
  if (bits_per_pixel != 24 && bits_per_pixel != 32)
    throw bad_file(file, "unsupported " + std::to_string(bits_per_pixel) + " bits per pixel");

  RgbImage image;
  image.width = static_cast<int>(little_u16(bytes, 12));
  image.height = static_cast<int>(little_u16(bytes, 14));
  const std::size_t stride = static_cast<std::size_t>(bits_per_pixel / 8);
  const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  const std::size_t data_start = kHeaderBytes + id_length;
  if (bytes.size() < data_start + pixels * stride)
    throw bad_file(file, "truncated: " + std::to_string(bytes.size()) + " bytes for " + std::to_string(image.width) +
                             "x" + std::to_string(image.height));

  // TGA stores BGR(A); without the origin bit the bottom row comes first.
  const bool top_first = (descriptor & kTopLeftOriginBit) != 0;
  image.rgb.resize(pixels * 3);
  for (int row = 0; row < image.height; ++row) {
    const int y = top_first ? row : image.height - 1 - row;
    for (int x = 0; x < image.width; ++x) {
      const std::size_t src =
          data_start + (static_cast<std::size_t>(row) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x)) * stride;
      const std::size_t dst =
          (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x)) * 3;
      image.rgb[dst + 0] = bytes[src + 2];
      image.rgb[dst + 1] = bytes[src + 1];
      image.rgb[dst + 2] = bytes[src + 0];
    }
  }
  return image;
}

void write_tga(const RgbImage& image, const std::filesystem::path& file) {
  std::array<std::uint8_t, kHeaderBytes> header{};
  header[2] = kUncompressedTrueColour;
  header[12] = static_cast<std::uint8_t>(image.width & 0xff);
  header[13] = static_cast<std::uint8_t>((image.width >> 8) & 0xff);
  header[14] = static_cast<std::uint8_t>(image.height & 0xff);
  header[15] = static_cast<std::uint8_t>((image.height >> 8) & 0xff);
  header[16] = 24;
  header[17] = kTopLeftOriginBit;

  std::vector<std::uint8_t> bgr(image.rgb.size());
  for (std::size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    bgr[i + 0] = image.rgb[i + 2];
    bgr[i + 1] = image.rgb[i + 1];
    bgr[i + 2] = image.rgb[i + 0];
  }
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(header.data()), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(bgr.data()), static_cast<std::streamsize>(bgr.size()));
  if (!out) throw bad_file(file, "cannot write");
}

}  // namespace rtaccel_compat
