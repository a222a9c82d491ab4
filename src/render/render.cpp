#include "rtaccel/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtaccel/gen/ray_generators.hpp"

namespace rtaccel::render {
namespace {

// Control colours of the heat scale (an "inferno"-like ramp); their Rec. 709
// luminances are about 0.001, 0.15, 0.34, 0.61 and 0.97.
constexpr std::array<std::array<double, 3>, 5> kHeatStops = {{
    {0.0 / 255, 0.0 / 255, 4.0 / 255},
    {87.0 / 255, 16.0 / 255, 110.0 / 255},
    {188.0 / 255, 55.0 / 255, 84.0 / 255},
    {249.0 / 255, 142.0 / 255, 9.0 / 255},
    {252.0 / 255, 255.0 / 255, 164.0 / 255},
}};

std::uint8_t to_byte(double value) {
  return std::uint8_t(std::lround(std::clamp(value, 0.0, 1.0) * 255.0));
}

Rgb8 to_rgb8(const std::array<double, 3>& rgb) { return {to_byte(rgb[0]), to_byte(rgb[1]), to_byte(rgb[2])}; }

// Display encoding for a linear shade (a plain 1/2.2 gamma).
std::uint8_t encode(double linear) { return to_byte(std::pow(std::clamp(linear, 0.0, 1.0), 1.0 / 2.2)); }

std::string format_cost(double value) {
  char buffer[32];
  if (value >= 1e6) {
    std::snprintf(buffer, sizeof buffer, "%.1fM", value / 1e6);
  } else if (value >= 1e4) {
    std::snprintf(buffer, sizeof buffer, "%.0fk", value / 1e3);
  } else if (value >= 10 || value == std::floor(value)) {
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.1f", value);
  }
  return buffer;
}

unsigned legend_scale(unsigned width) { return std::max(1u, width / 256); }

constexpr Rgb8 kLegendBackground{24, 24, 24};
constexpr Rgb8 kLegendInk{230, 230, 230};
constexpr Rgb8 kBarFrame{150, 150, 150};

void check_sizes(std::size_t items, unsigned width, unsigned height, const char* what) {
  if (items != std::size_t(width) * height) {
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(items) + " rays for a " +
                                std::to_string(width) + "x" + std::to_string(height) + " image");
  }
}

}  // namespace

std::array<double, 3> heat_colour_linear(double t) {
  if (!(t > 0.0)) t = 0.0;  // also NaN
  if (t > 1.0) t = 1.0;
  const double position = t * double(kHeatStops.size() - 1);
  const std::size_t low = std::min(std::size_t(position), kHeatStops.size() - 2);
  const double f = position - double(low);
  std::array<double, 3> rgb{};
  for (int c = 0; c < 3; ++c) rgb[c] = kHeatStops[low][c] * (1.0 - f) + kHeatStops[low + 1][c] * f;
  return rgb;
}

Rgb8 heat_colour(double t) { return to_rgb8(heat_colour_linear(t)); }

double luminance(const std::array<double, 3>& rgb) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

double cost_percentile(std::span<const RayCost> costs, double fraction) {
  if (costs.empty()) return 0.0;
  std::vector<double> values(costs.size());
  std::transform(costs.begin(), costs.end(), values.begin(), ray_cost);
  fraction = std::clamp(fraction, 0.0, 1.0);
  // Nearest rank: the smallest value with at least `fraction` of all values at or below it.
  std::size_t rank = std::size_t(std::ceil(fraction * double(values.size())));
  rank = std::clamp<std::size_t>(rank, 1, values.size());
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(rank - 1), values.end());
  return values[rank - 1];
}

unsigned heatmap_legend_height(unsigned width) { return 38 * legend_scale(width); }

Image heatmap_image(std::span<const RayCost> costs, unsigned width, unsigned height, const HeatmapOptions& options) {
  check_sizes(costs.size(), width, height, "heatmap_image");
  double scale_max = options.scale_max;
  double largest = 0.0;
  for (const RayCost& cost : costs) largest = std::max(largest, ray_cost(cost));
  if (!(scale_max > 0.0)) scale_max = largest > 0.0 ? largest : 1.0;

  const unsigned legend = heatmap_legend_height(width);
  Image image(width, height + legend, kLegendBackground);
  for (unsigned row = 0; row < height; ++row) {
    for (unsigned col = 0; col < width; ++col) {
      image.at(col, row) = heat_colour(ray_cost(costs[std::size_t(row) * width + col]) / scale_max);
    }
  }

  const long s = long(legend_scale(width));
  if (!options.title.empty()) draw_text(image, 2 * s, 2 * s, options.title, {255, 255, 255}, unsigned(s), true);

  // The colour bar, framed, with ticks at 0, half and the top.
  const long top = long(height);
  const long pad = 3 * s;
  const long bar_x0 = pad, bar_x1 = long(width) - pad;  // [bar_x0, bar_x1)
  const long bar_y = top + pad, bar_h = 8 * s;
  if (bar_x1 - bar_x0 < 4) return image;
  image.fill_rect(bar_x0 - 1, bar_y - 1, bar_x1 - bar_x0 + 2, bar_h + 2, kBarFrame);
  const long bar_w = bar_x1 - bar_x0;
  for (long x = bar_x0; x < bar_x1; ++x) {
    image.fill_rect(x, bar_y, 1, bar_h, heat_colour(double(x - bar_x0) / double(bar_w - 1)));
  }
  const long tick_y = bar_y + bar_h + 1;
  const long ticks[3] = {bar_x0, bar_x0 + (bar_w - 1) / 2, bar_x1 - 1};
  for (long x : ticks) image.fill_rect(x, tick_y, 1, 2 * s, kLegendInk);

  const long label_y = tick_y + 2 * s + s;
  const std::string low = "0";
  const std::string mid = format_cost(scale_max / 2);
  const std::string high = format_cost(scale_max) + (largest > scale_max ? "+" : "");
  const long low_w = long(text_width(low, unsigned(s)));
  const long mid_w = long(text_width(mid, unsigned(s)));
  const long high_w = long(text_width(high, unsigned(s)));
  draw_text(image, bar_x0, label_y, low, kLegendInk, unsigned(s));
  const long high_x = std::max(bar_x0 + low_w + 2 * s, bar_x1 - high_w);
  draw_text(image, high_x, label_y, high, kLegendInk, unsigned(s));
  const long mid_x = ticks[1] - mid_w / 2;
  if (mid_x > bar_x0 + low_w + 2 * s && mid_x + mid_w + 2 * s < high_x) {
    draw_text(image, mid_x, label_y, mid, kLegendInk, unsigned(s));
  }

  // The unit, or a shorter wording when the image is narrow.
  const long unit_y = label_y + 11 * s;
  for (const std::string& unit : {options.unit, std::string("cost per ray")}) {
    if (!unit.empty() && long(text_width(unit, unsigned(s))) <= bar_w) {
      draw_text(image, bar_x0, unit_y, unit, kLegendInk, unsigned(s));
      break;
    }
  }
  return image;
}

Image shaded_image(const TriangleMesh& mesh, std::span<const Ray> rays, std::span<const Hit> hits, unsigned width,
                   unsigned height) {
  const gen::HitTriangle triangle = [&mesh](const Hit& hit, std::array<Vec3f, 3>& corners) {
    return gen::mesh_triangle(mesh, hit, corners);
  };
  return shaded_image(triangle, rays, hits, width, height);
}

Image shaded_image(const gen::HitTriangle& triangle, std::span<const Ray> rays, std::span<const Hit> hits,
                   unsigned width, unsigned height) {
  check_sizes(rays.size(), width, height, "shaded_image");
  check_sizes(hits.size(), width, height, "shaded_image");
  const Vec3f key = normalize(Vec3f(-0.5f, 1.0f, 0.3f));
  constexpr double kBase[3] = {0.80, 0.76, 0.68};
  Image image(width, height);
  for (unsigned row = 0; row < height; ++row) {
    const double fade = height > 1 ? double(row) / double(height - 1) : 0.0;
    const Rgb8 background{std::uint8_t(46 - 26 * fade), std::uint8_t(52 - 28 * fade), std::uint8_t(62 - 30 * fade)};
    for (unsigned col = 0; col < width; ++col) {
      const std::size_t i = std::size_t(row) * width + col;
      const Hit& hit = hits[i];
      image.at(col, row) = background;
      std::array<Vec3f, 3> corners;
      if (!hit.is_hit() || !triangle(hit, corners)) continue;
      const Vec3f a = corners[0], b = corners[1], c = corners[2];
      Vec3f n = cross(b - a, c - a);
      const float n_length = length(n);
      if (!(n_length > 0.0f) || !std::isfinite(n_length)) continue;
      n = n / n_length;
      const Vec3f d = normalize(rays[i].dir);
      if (dot(n, d) > 0.0f) n = -n;  // two-sided: the side the ray sees
      const double diffuse = std::max(0.0f, dot(n, key));
      const double head = std::max(0.0f, -dot(n, d));
      const double shade = 0.06 + 0.62 * diffuse + 0.32 * head;
      image.at(col, row) = {encode(kBase[0] * shade), encode(kBase[1] * shade), encode(kBase[2] * shade)};
    }
  }
  return image;
}

Image depth_image(std::span<const Hit> hits, unsigned width, unsigned height) {
  check_sizes(hits.size(), width, height, "depth_image");
  float nearest = std::numeric_limits<float>::infinity(), farthest = -nearest;
  for (const Hit& hit : hits) {
    if (!hit.is_hit() || !std::isfinite(hit.t)) continue;
    nearest = std::min(nearest, hit.t);
    farthest = std::max(farthest, hit.t);
  }
  Image image(width, height);
  const double range = farthest > nearest ? double(farthest) - double(nearest) : 1.0;
  for (unsigned row = 0; row < height; ++row) {
    for (unsigned col = 0; col < width; ++col) {
      const Hit& hit = hits[std::size_t(row) * width + col];
      if (!hit.is_hit() || !std::isfinite(hit.t)) continue;
      // Near 1.0 (white) to farthest 0.15, so the farthest hit still differs from a miss.
      const double level = 1.0 - 0.85 * (double(hit.t) - double(nearest)) / range;
      const std::uint8_t v = to_byte(level);
      image.at(col, row) = {v, v, v};
    }
  }
  return image;
}

RenderMode parse_render_mode(const std::string& name) {
  if (name == "shaded") return RenderMode::shaded;
  if (name == "heatmap") return RenderMode::heatmap;
  if (name == "depth") return RenderMode::depth;
  throw std::invalid_argument("unknown render mode \"" + name + "\" (expected shaded, heatmap or depth)");
}

const char* to_string(RenderMode mode) {
  switch (mode) {
    case RenderMode::shaded: return "shaded";
    case RenderMode::heatmap: return "heatmap";
    case RenderMode::depth: return "depth";
  }
  return "unknown";
}

namespace {

std::vector<Ray> primary_rays(const gen::TraceTarget& target, unsigned width, unsigned height) {
  gen::RayOptions options;
  options.width = width;
  options.height = height;
  return gen::generate_rays(gen::RayKind::primary, target, options);
}

}  // namespace

Image render_mesh(const TriangleMesh& mesh, const Accelerator& accel, RenderMode mode, unsigned width,
                  unsigned height) {
  const gen::TraceTarget target = gen::mesh_target(mesh, accel);
  if (mode != RenderMode::heatmap) return render_target(target, mode, width, height);
  const std::vector<Ray> rays = primary_rays(target, width, height);
  std::vector<Hit> hits(rays.size());
  std::vector<RayCost> costs(rays.size());
  accel.intersect_counting(rays, hits, costs);
  HeatmapOptions heat;
  heat.scale_max = cost_percentile(costs, 0.99);
  heat.title = accel.stats().accel;
  return heatmap_image(costs, width, height, heat);
}

Image render_target(const gen::TraceTarget& target, RenderMode mode, unsigned width, unsigned height) {
  if (mode == RenderMode::heatmap)
    throw std::invalid_argument("heatmap: only a single mesh's structure counts its traversal cost (render_mesh)");
  const std::vector<Ray> rays = primary_rays(target, width, height);
  std::vector<Hit> hits(rays.size());
  target.intersect(rays, hits);
  if (mode == RenderMode::depth) return depth_image(hits, width, height);
  return shaded_image(target.triangle, rays, hits, width, height);
}

}  // namespace rtaccel::render
