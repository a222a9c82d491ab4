// The pictures: the heat colour scale, the heat map's colour bar and labels,
// PNG files read back with stb_image, and the three render modes.
#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "rtaccel/gen/procedural_mesh.hpp"
#include "rtaccel/io/io_error.hpp"
#include "rtaccel/render/image.hpp"
#include "rtaccel/render/render.hpp"

namespace {

namespace render = rtaccel::render;
using render::Image;
using render::Rgb8;

double luminance8(Rgb8 c) { return render::luminance({c.r / 255.0, c.g / 255.0, c.b / 255.0}); }

std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("rtaccel_render_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct Decoded {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
};

Decoded read_png(const std::filesystem::path& file) {
  Decoded decoded;
  unsigned char* data = stbi_load(file.string().c_str(), &decoded.width, &decoded.height, &decoded.channels, 3);
  if (data != nullptr) {
    decoded.pixels.assign(data, data + std::size_t(decoded.width) * std::size_t(decoded.height) * 3);
    stbi_image_free(data);
  }
  return decoded;
}

TEST(HeatColour, LuminanceRisesStrictlyWithValue) {
  double previous = -1;
  for (int i = 0; i <= 4096; ++i) {
    const double lum = render::luminance(render::heat_colour_linear(i / 4096.0));
    EXPECT_GT(lum, previous) << "at t = " << i / 4096.0;
    previous = lum;
  }
  // Rounded to 8 bits: never darker by more than rounding, and clearly
  // brighter over any step of 1/64.
  for (int i = 0; i < 256; ++i) {
    EXPECT_GE(luminance8(render::heat_colour((i + 1) / 256.0)), luminance8(render::heat_colour(i / 256.0)) - 0.5 / 255);
  }
  for (int i = 0; i < 64; ++i) {
    EXPECT_GT(luminance8(render::heat_colour((i + 1) / 64.0)), luminance8(render::heat_colour(i / 64.0)) + 2.0 / 255);
  }
}

TEST(HeatColour, ClampsOutOfRangeAndNan) {
  EXPECT_EQ(render::heat_colour(-3.0), render::heat_colour(0.0));
  EXPECT_EQ(render::heat_colour(7.0), render::heat_colour(1.0));
  EXPECT_EQ(render::heat_colour(std::numeric_limits<double>::quiet_NaN()), render::heat_colour(0.0));
  EXPECT_LT(luminance8(render::heat_colour(0.0)), 0.02);
  EXPECT_GT(luminance8(render::heat_colour(1.0)), 0.9);
}

TEST(CostPercentile, NearestRank) {
  std::vector<rtaccel::RayCost> costs;
  for (std::uint32_t i = 1; i <= 100; ++i) costs.push_back({i, 0});
  EXPECT_EQ(render::cost_percentile(costs, 0.99), 99.0);
  EXPECT_EQ(render::cost_percentile(costs, 1.0), 100.0);
  EXPECT_EQ(render::cost_percentile(costs, 0.0), 1.0);
  EXPECT_EQ(render::cost_percentile({}, 0.99), 0.0);
  const std::vector<rtaccel::RayCost> mixed = {{3, 4}};
  EXPECT_EQ(render::cost_percentile(mixed, 0.5), 7.0);
}

// A w x h cost image rising left to right from 0 to 2 * scale.
std::vector<rtaccel::RayCost> ramp(unsigned w, unsigned h, std::uint32_t top) {
  std::vector<rtaccel::RayCost> costs;
  for (unsigned row = 0; row < h; ++row) {
    for (unsigned col = 0; col < w; ++col) costs.push_back({top * col / (w - 1), row % 2});
  }
  return costs;
}

TEST(Heatmap, PixelsFollowTheScaleAndClamp) {
  const unsigned w = 64, h = 20;
  const std::vector<rtaccel::RayCost> costs = ramp(w, h, 200);
  render::HeatmapOptions options;
  options.scale_max = 100;
  const Image image = render::heatmap_image(costs, w, h, options);
  ASSERT_EQ(image.width(), w);
  ASSERT_EQ(image.height(), h + render::heatmap_legend_height(w));
  for (unsigned row = 0; row < h; ++row) {
    for (unsigned col = 0; col < w; ++col) {
      const double cost = render::ray_cost(costs[row * w + col]);
      ASSERT_EQ(image.at(col, row), render::heat_colour(cost / 100.0)) << col << "," << row;
    }
  }
  // Everything at or above the scale top has the top colour.
  EXPECT_EQ(image.at(w - 1, 0), render::heat_colour(1.0));
  EXPECT_EQ(image.at(w / 2 + 1, 0), render::heat_colour(1.0));
}

// Counts pixels of the legend strip equal to `colour`.
std::size_t count_in_legend(const Image& image, unsigned height, Rgb8 colour) {
  std::size_t count = 0;
  for (unsigned row = height; row < image.height(); ++row) {
    for (unsigned col = 0; col < image.width(); ++col) count += image.at(col, row) == colour;
  }
  return count;
}

TEST(Heatmap, DrawsTheColourBarAndItsLabels) {
  const unsigned w = 256, h = 32;
  const std::vector<rtaccel::RayCost> costs = ramp(w, h, 50);
  render::HeatmapOptions options;
  options.scale_max = 40;
  const Image image = render::heatmap_image(costs, w, h, options);
  ASSERT_EQ(image.height(), h + render::heatmap_legend_height(w));

  // The bar: one row through it rises in luminance from the bottom colour to the top colour.
  unsigned bar_row = 0;
  for (unsigned row = h; row < image.height() && bar_row == 0; ++row) {
    for (unsigned col = 0; col < w; ++col) {
      if (image.at(col, row) == render::heat_colour(1.0)) {
        bar_row = row;
        break;
      }
    }
  }
  ASSERT_NE(bar_row, 0u) << "no colour bar found";
  unsigned first = w, last = 0;
  for (unsigned col = 0; col < w; ++col) {
    const Rgb8 c = image.at(col, bar_row);
    if (c == render::heat_colour(0.0) && first == w) first = col;
    if (c == render::heat_colour(1.0)) last = col;
  }
  ASSERT_LT(first, last);
  EXPECT_GT(last - first, w * 3 / 4) << "the bar spans most of the width";
  for (unsigned col = first + 1; col <= last; ++col) {
    EXPECT_GE(luminance8(image.at(col, bar_row)), luminance8(image.at(col - 1, bar_row)) - 0.5 / 255);
  }

  // The labels: light ink in the legend, and different text for a different scale.
  const Rgb8 ink{230, 230, 230};
  const std::size_t ink_pixels = count_in_legend(image, h, ink);
  EXPECT_GT(ink_pixels, 50u);
  options.scale_max = 12345;
  const Image other = render::heatmap_image(costs, w, h, options);
  bool labels_differ = false;
  for (unsigned row = bar_row + 1; row < image.height() && !labels_differ; ++row) {
    for (unsigned col = 0; col < w; ++col) labels_differ |= !(image.at(col, row) == other.at(col, row));
  }
  EXPECT_TRUE(labels_differ) << "the scale's labels do not depend on the scale";

  // A title is drawn in the top-left corner, in white.
  options.title = "bvh-sah";
  const Image titled = render::heatmap_image(costs, w, h, options);
  std::size_t white = 0;
  for (unsigned row = 0; row < 20; ++row) {
    for (unsigned col = 0; col < 60; ++col) white += titled.at(col, row) == Rgb8{255, 255, 255};
  }
  EXPECT_GT(white, 20u);
}

TEST(Heatmap, WrongCostCountThrows) {
  const std::vector<rtaccel::RayCost> costs(10);
  EXPECT_THROW(render::heatmap_image(costs, 4, 4, {}), std::invalid_argument);
}

TEST(Text, DrawsInkWithinItsBox) {
  Image image(100, 30, {0, 0, 0});
  const unsigned width = render::text_width("0123", 2);
  EXPECT_GT(width, 20u);
  render::draw_text(image, 5, 5, "0123", {255, 0, 0}, 2);
  std::size_t red = 0, outside = 0;
  for (unsigned row = 0; row < image.height(); ++row) {
    for (unsigned col = 0; col < image.width(); ++col) {
      if (image.at(col, row) == Rgb8{255, 0, 0}) {
        ++red;
        if (col < 5 || col >= 5 + width || row < 5 || row >= 5 + render::text_height(2)) ++outside;
      }
    }
  }
  EXPECT_GT(red, 40u);
  EXPECT_EQ(outside, 0u);
  // Unprintable bytes and text running off the image are harmless.
  render::draw_text(image, 90, 25, "\x01\xff~ long text", {1, 2, 3}, 3, true);
}

TEST(Png, WrittenAndReadBack) {
  const std::filesystem::path dir = temp_dir("png");
  Image image(37, 21, {10, 20, 30});
  for (unsigned row = 0; row < image.height(); ++row) {
    for (unsigned col = 0; col < image.width(); ++col) {
      image.at(col, row) = {std::uint8_t(col * 7), std::uint8_t(row * 11), std::uint8_t(col ^ row)};
    }
  }
  const std::filesystem::path file = dir / "pattern.png";
  render::write_png(image, file);
  const Decoded decoded = read_png(file);
  ASSERT_EQ(decoded.width, 37);
  ASSERT_EQ(decoded.height, 21);
  EXPECT_EQ(decoded.channels, 3);
  for (unsigned row = 0; row < image.height(); ++row) {
    for (unsigned col = 0; col < image.width(); ++col) {
      const unsigned char* p = &decoded.pixels[(row * image.width() + col) * 3];
      ASSERT_EQ((Rgb8{p[0], p[1], p[2]}), image.at(col, row));
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Png, UnwritableFileIsAnIoErrorNamingIt) {
  const Image image(4, 4);
  try {
    render::write_png(image, "/nonexistent-folder/x.png");
    FAIL() << "no error";
  } catch (const rtaccel::io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/x.png"), std::string::npos);
  }
  EXPECT_THROW(render::write_png(Image(), "/tmp/empty.png"), rtaccel::io::IoError);
}

TEST(Render, ModesOnTheSphere) {
  const rtaccel::TriangleMesh mesh = rtaccel::gen::displaced_sphere(12);
  rtaccel::BuildOptions options;
  options.accel = "bvh-sah";
  const auto accel = rtaccel::make_accelerator(mesh, options);
  const unsigned w = 48, h = 40;

  const Image shaded = render::render_mesh(mesh, *accel, render::RenderMode::shaded, w, h);
  ASSERT_EQ(shaded.width(), w);
  ASSERT_EQ(shaded.height(), h);
  // The sphere fills the centre; the corners are background (the camera frames the whole box).
  const Rgb8 centre = shaded.at(w / 2, h / 2), corner = shaded.at(0, 0);
  EXPECT_FALSE(centre == corner);
  EXPECT_GT(luminance8(centre), luminance8(corner));

  const Image depth = render::render_mesh(mesh, *accel, render::RenderMode::depth, w, h);
  ASSERT_EQ(depth.width(), w);
  ASSERT_EQ(depth.height(), h);
  EXPECT_EQ(depth.at(0, 0), (Rgb8{0, 0, 0}));
  EXPECT_GT(depth.at(w / 2, h / 2).r, 100);

  const Image heat = render::render_mesh(mesh, *accel, render::RenderMode::heatmap, w, h);
  EXPECT_EQ(heat.width(), w);
  EXPECT_EQ(heat.height(), h + render::heatmap_legend_height(w));

  EXPECT_EQ(render::parse_render_mode("depth"), render::RenderMode::depth);
  EXPECT_THROW(render::parse_render_mode("wireframe"), std::invalid_argument);
}

// render_target on the sphere scaled by 2 (as a TraceTarget traced by the
// sphere's structure) draws exactly the sphere's pictures: the camera
// scales with the box, normals and relative depths do not change, and a
// scale by 2 is exact in floats.
TEST(Render, TargetPicturesMatchTheMeshs) {
  const rtaccel::TriangleMesh mesh = rtaccel::gen::displaced_sphere(12);
  rtaccel::BuildOptions options;
  options.accel = "bvh-sah";
  const auto accel = rtaccel::make_accelerator(mesh, options);
  rtaccel::gen::TraceTarget doubled;
  doubled.bounds = {mesh.bounds().min * 2.0f, mesh.bounds().max * 2.0f};
  doubled.intersect = [&](std::span<const rtaccel::Ray> rays, std::span<rtaccel::Hit> hits) {
    std::vector<rtaccel::Ray> halved(rays.begin(), rays.end());
    for (rtaccel::Ray& ray : halved) {
      ray.org = ray.org * 0.5f;
      ray.dir = ray.dir * 0.5f;
    }
    accel->intersect(halved, hits);
  };
  doubled.triangle = [&](const rtaccel::Hit& hit, std::array<rtaccel::Vec3f, 3>& corners) {
    if (!rtaccel::gen::mesh_triangle(mesh, hit, corners)) return false;
    for (rtaccel::Vec3f& corner : corners) corner = corner * 2.0f;
    return true;
  };
  const unsigned w = 40, h = 32;
  for (const render::RenderMode mode : {render::RenderMode::shaded, render::RenderMode::depth}) {
    const Image expected = render::render_mesh(mesh, *accel, mode, w, h);
    const Image actual = render::render_target(doubled, mode, w, h);
    ASSERT_EQ(actual.width(), w);
    ASSERT_EQ(actual.height(), h);
    for (unsigned row = 0; row < h; ++row)
      for (unsigned col = 0; col < w; ++col)
        ASSERT_EQ(actual.at(col, row), expected.at(col, row)) << render::to_string(mode) << " " << col << "," << row;
  }
  // Heat maps count an Accelerator's traversal steps; a target has none.
  EXPECT_THROW(render::render_target(doubled, render::RenderMode::heatmap, w, h), std::invalid_argument);
}

}  // namespace
