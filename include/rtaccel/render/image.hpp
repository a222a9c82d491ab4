// An 8-bit RGB raster, its PNG file, and the few drawing operations the
// pictures need (rectangles, text). PNG encoding is stb_image_write's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rtaccel::render {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  constexpr bool operator==(const Rgb8&) const = default;
};

class Image {
 public:
  Image() = default;
  Image(unsigned width, unsigned height, Rgb8 fill = {});

  unsigned width() const { return width_; }
  unsigned height() const { return height_; }
  bool empty() const { return width_ == 0 || height_ == 0; }

  // Row 0 is the top row. at() does not check bounds; set() ignores pixels
  // outside the image.
  Rgb8& at(unsigned x, unsigned y) { return pixels_[std::size_t(y) * width_ + x]; }
  const Rgb8& at(unsigned x, unsigned y) const { return pixels_[std::size_t(y) * width_ + x]; }
  void set(long x, long y, Rgb8 colour);

  // Fills [x, x + w) x [y, y + h), clipped to the image.
  void fill_rect(long x, long y, long w, long h, Rgb8 colour);

  // Copies `other` with its top-left corner at (x, y), clipped.
  void blit(const Image& other, long x, long y);

  const std::vector<Rgb8>& pixels() const { return pixels_; }

 private:
  unsigned width_ = 0;
  unsigned height_ = 0;
  std::vector<Rgb8> pixels_;
};

static_assert(sizeof(Rgb8) == 3, "Image pixels are handed to the PNG encoder as packed RGB");

// Writes the image as an 8-bit RGB PNG. Throws rtaccel::io::IoError naming
// the file when it cannot be written (or the image is empty).
void write_png(const Image& image, const std::filesystem::path& file);

// ---- text ------------------------------------------------------------------
// A small stroke font (stb_easy_font: printable ASCII, other bytes are drawn
// as '?'), each font pixel drawn as a scale x scale square. At scale 1 a
// capital is 7 pixels high and a line 12 pixels.

// Width and height in pixels of `text` drawn at `scale` (one line of text
// is text_height(1) = 12 * scale pixels high, including space below).
unsigned text_width(const std::string& text, unsigned scale = 1);
unsigned text_height(unsigned scale = 1);

// Draws `text` with its top-left corner at (x, y). With `shadow` each stroke
// also gets a 1-scale-pixel dark offset copy, so it reads on any background.
void draw_text(Image& image, long x, long y, const std::string& text, Rgb8 colour, unsigned scale = 1,
               bool shadow = false);

}  // namespace rtaccel::render
