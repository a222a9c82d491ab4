#include "rtaccel/render/image.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include <stb/stb_easy_font.h>
#include <stb/stb_image_write.h>

#include "rtaccel/io/io_error.hpp"

namespace rtaccel::render {

Image::Image(unsigned width, unsigned height, Rgb8 fill)
    : width_(width), height_(height), pixels_(std::size_t(width) * height, fill) {}

void Image::set(long x, long y, Rgb8 colour) {
  if (x < 0 || y < 0 || x >= long(width_) || y >= long(height_)) return;
  at(unsigned(x), unsigned(y)) = colour;
}

void Image::fill_rect(long x, long y, long w, long h, Rgb8 colour) {
  const long x0 = std::max(0L, x), y0 = std::max(0L, y);
  const long x1 = std::min(long(width_), x + w), y1 = std::min(long(height_), y + h);
  for (long row = y0; row < y1; ++row) {
    for (long col = x0; col < x1; ++col) at(unsigned(col), unsigned(row)) = colour;
  }
}

void Image::blit(const Image& other, long x, long y) {
  for (unsigned row = 0; row < other.height(); ++row) {
    for (unsigned col = 0; col < other.width(); ++col) set(x + long(col), y + long(row), other.at(col, row));
  }
}

void write_png(const Image& image, const std::filesystem::path& file) {
  if (image.empty()) throw io::IoError(file, "cannot write an empty image");
  const std::string name = file.string();
  const int ok = stbi_write_png(name.c_str(), int(image.width()), int(image.height()), 3, image.pixels().data(),
                                int(image.width() * 3));
  if (ok == 0) throw io::IoError(file, "cannot write the PNG file");
}

namespace {

// stb_easy_font indexes its tables by (char - 32) up to '~'.
std::vector<char> printable(const std::string& text) {
  std::vector<char> out;
  out.reserve(text.size() + 1);
  for (char c : text) out.push_back(c >= 32 && c <= 126 ? c : '?');
  out.push_back('\0');
  return out;
}

}  // namespace

unsigned text_width(const std::string& text, unsigned scale) {
  std::vector<char> buffer = printable(text);
  return unsigned(stb_easy_font_width(buffer.data())) * scale;
}

unsigned text_height(unsigned scale) { return 12 * scale; }

void draw_text(Image& image, long x, long y, const std::string& text, Rgb8 colour, unsigned scale, bool shadow) {
  std::vector<char> buffer = printable(text);
  // stb_easy_font: about 270 bytes per character; each quad is 4 vertices of
  // 16 bytes (x, y, z floats and 4 colour bytes).
  std::vector<char> vertices(buffer.size() * 400 + 64);
  const int quads = stb_easy_font_print(0.0f, 0.0f, buffer.data(), nullptr, vertices.data(), int(vertices.size()));
  auto vertex = [&](int index, int component) {
    float value = 0;
    std::copy_n(vertices.data() + std::size_t(index) * 16 + std::size_t(component) * 4, sizeof(float),
                reinterpret_cast<char*>(&value));
    return value;
  };
  const long s = long(scale);
  for (int pass = shadow ? 0 : 1; pass < 2; ++pass) {
    const long offset = pass == 0 ? s : 0;
    const Rgb8 ink = pass == 0 ? Rgb8{0, 0, 0} : colour;
    for (int q = 0; q < quads; ++q) {
      // The quads are axis-aligned with integer corners: vertex 0 is the
      // top-left and vertex 2 the bottom-right corner.
      const long qx0 = long(vertex(4 * q, 0)), qy0 = long(vertex(4 * q, 1));
      const long qx1 = long(vertex(4 * q + 2, 0)), qy1 = long(vertex(4 * q + 2, 1));
      image.fill_rect(x + qx0 * s + offset, y + qy0 * s + offset, (qx1 - qx0) * s, (qy1 - qy0) * s, ink);
    }
  }
}

}  // namespace rtaccel::render
