#include "bench/line_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "bench/number_format.hpp"

namespace rtaccel::bench {
namespace {

constexpr render::Rgb8 kBackground{255, 255, 255};
constexpr render::Rgb8 kInk{40, 40, 40};
constexpr render::Rgb8 kGrid{225, 225, 225};

// The stroke font's pixel size: one font pixel per 400 pixels of width, so
// that labels stay readable when the chart is scaled down in a report.
unsigned font_scale(const LineChart& chart) { return std::max(1u, chart.width / 400); }

// 1, 2 or 5 times a power of ten: the tick step closest above range / ticks.
double nice_step(double range, int ticks) {
  if (!(range > 0) || !std::isfinite(range)) return 1;
  const double raw = range / ticks;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 5.0, 10.0}) {
    if (factor * power >= raw * (1 - 1e-9)) return factor * power;
  }
  return 10 * power;
}

// A label with as many decimals as the step needs ("0.5", "10", "1,500"):
// steps are 1, 2 or 5 times 10^k, so -k decimals.
std::string tick_label(double value, double step) {
  if (std::fabs(value) < step * 1e-6) return "0";
  const int decimals = std::max(0, -int(std::floor(std::log10(step) + 1e-9)));
  if (decimals == 0) {
    const long long whole = std::llround(value);
    std::string text = with_commas(std::uint64_t(whole < 0 ? -whole : whole));
    if (whole < 0) text.insert(0, 1, '-');  // not "-" + text: GCC 12 warns falsely (-Wrestrict)
    return text;
  }
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// The legend's entries, laid out in rows under the x axis label: a sample
// of the line, then the name.
struct LegendLayout {
  std::vector<long> x, row;  // per series: the entry's left edge and row
  long rows = 0;
};

LegendLayout legend_layout(const LineChart& chart, long left, long right, unsigned scale) {
  const long s = long(scale), sample = 24 * s, gap = 16 * s;
  LegendLayout layout;
  long x = left;
  for (const ChartSeries& series : chart.series) {
    const long width = sample + 4 * s + long(render::text_width(series.name, scale));
    if (x > left && x + width > right) {
      x = left;
      ++layout.rows;
    }
    layout.x.push_back(x);
    layout.row.push_back(layout.rows);
    x += width + gap;
  }
  if (!chart.series.empty()) ++layout.rows;
  return layout;
}

void draw_segment(render::Image& image, const ChartFrame& frame, double x0, double y0, double x1, double y1,
                  render::Rgb8 colour, bool dashed, double& dash_phase) {
  const double length = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, int(std::ceil(length * 2)));  // half-pixel samples
  for (int i = 0; i <= steps; ++i) {
    const double f = double(i) / steps;
    const double x = x0 + (x1 - x0) * f, y = y0 + (y1 - y0) * f;
    if (i > 0) dash_phase += length / steps;
    // Dashes of 8 pixels with gaps of 5.
    if (dashed && std::fmod(dash_phase, 13.0) >= 8.0) continue;
    const long px = std::lround(x), py = std::lround(y);
    if (px < frame.left || px > frame.right || py < frame.top || py > frame.bottom) continue;
    image.fill_rect(px, py, 2, 2, colour);
  }
}

}  // namespace

double ChartFrame::to_x(double x) const { return double(left) + (x - x_min) / (x_max - x_min) * double(right - left); }
double ChartFrame::to_y(double y) const { return double(bottom) - (y - y_min) / (y_max - y_min) * double(bottom - top); }
long ChartFrame::pixel_x(double x) const { return std::lround(to_x(x)); }
long ChartFrame::pixel_y(double y) const { return std::lround(to_y(y)); }

ChartFrame chart_frame(const LineChart& chart) {
  ChartFrame frame;
  double x_low = std::numeric_limits<double>::infinity(), x_high = -x_low, y_high = 0;
  for (const ChartSeries& series : chart.series) {
    for (std::size_t i = 0; i < series.x.size() && i < series.y.size(); ++i) {
      if (!std::isfinite(series.x[i])) continue;
      x_low = std::min(x_low, series.x[i]);
      x_high = std::max(x_high, series.x[i]);
      if (std::isfinite(series.y[i])) y_high = std::max(y_high, series.y[i]);
    }
  }
  if (chart.x_min < chart.x_max) {
    frame.x_min = chart.x_min;
    frame.x_max = chart.x_max;
  } else if (x_low < x_high) {
    frame.x_min = x_low;
    frame.x_max = x_high;
  } else {
    frame.x_min = std::isfinite(x_low) ? x_low : 0;
    frame.x_max = frame.x_min + 1;
  }
  if (chart.y_min < chart.y_max) {
    frame.y_min = chart.y_min;
    frame.y_max = chart.y_max;
    frame.y_tick = nice_step(frame.y_max - frame.y_min, 5);
  } else {
    frame.y_min = 0;
    frame.y_tick = nice_step(y_high > 0 ? y_high : 1, 5);
    frame.y_max = std::max(frame.y_tick, std::ceil(y_high / frame.y_tick * (1 - 1e-9)) * frame.y_tick);
  }

  // Margins: the widest y label on the left, a line of tick labels and the x
  // axis label below, the title and the y axis label above.
  const unsigned scale = font_scale(chart);
  unsigned label_width = 0;
  for (double y = frame.y_min; y <= frame.y_max + frame.y_tick * 1e-6; y += frame.y_tick) {
    label_width = std::max(label_width, render::text_width(tick_label(y, frame.y_tick), scale));
  }
  const long line = long(render::text_height(scale));
  frame.left = long(label_width) + 6 * long(scale) + 4;
  frame.right = long(chart.width) - 12 * long(scale) - 1;
  frame.top = 2 * line + 4 * long(scale);
  const LegendLayout legend = legend_layout(chart, frame.left, frame.right, scale);
  frame.bottom = long(chart.height) - (2 + legend.rows) * line - 6 * long(scale) - 1;
  if (frame.right <= frame.left) frame.right = frame.left + 1;
  if (frame.bottom <= frame.top) frame.bottom = frame.top + 1;
  return frame;
}

render::Image draw_line_chart(const LineChart& chart) {
  render::Image image(chart.width, chart.height, kBackground);
  const ChartFrame frame = chart_frame(chart);
  const unsigned scale = font_scale(chart);
  const long s = long(scale);
  const long line = long(render::text_height(scale));

  // Horizontal grid lines and y labels, then x ticks and labels.
  for (double y = frame.y_min; y <= frame.y_max + frame.y_tick * 1e-6; y += frame.y_tick) {
    const long py = frame.pixel_y(y);
    image.fill_rect(frame.left, py, frame.right - frame.left + 1, 1, kGrid);
    const std::string label = tick_label(y, frame.y_tick);
    render::draw_text(image, frame.left - 4 * s - long(render::text_width(label, scale)), py - 4 * s, label, kInk,
                      scale);
  }
  const double x_tick = nice_step(frame.x_max - frame.x_min, 8);
  for (double x = std::ceil(frame.x_min / x_tick) * x_tick; x <= frame.x_max + x_tick * 1e-6; x += x_tick) {
    const long px = frame.pixel_x(x);
    image.fill_rect(px, frame.bottom + 1, 1, 3 * s, kInk);
    const std::string label = tick_label(x, x_tick);
    render::draw_text(image, px - long(render::text_width(label, scale)) / 2, frame.bottom + 5 * s, label, kInk,
                      scale);
  }
  // The axes.
  image.fill_rect(frame.left - 1, frame.top, 2, frame.bottom - frame.top + 2, kInk);
  image.fill_rect(frame.left - 1, frame.bottom, frame.right - frame.left + 2, 2, kInk);

  render::draw_text(image, frame.left, 2 * s, chart.title, kInk, scale);
  render::draw_text(image, 4 * s, frame.top - line, chart.y_label, kInk, scale);
  render::draw_text(image, (frame.left + frame.right - long(render::text_width(chart.x_label, scale))) / 2,
                    frame.bottom + line + 6 * s, chart.x_label, kInk, scale);

  for (const ChartSeries& series : chart.series) {
    double dash_phase = 0;
    for (std::size_t i = 1; i < series.x.size() && i < series.y.size(); ++i) {
      if (!std::isfinite(series.y[i - 1]) || !std::isfinite(series.y[i])) continue;
      const double x0 = frame.to_x(series.x[i - 1]), y0 = frame.to_y(series.y[i - 1]);
      const double x1 = frame.to_x(series.x[i]), y1 = frame.to_y(series.y[i]);
      draw_segment(image, frame, x0, y0, x1, y1, series.colour, series.dashed, dash_phase);
    }
    if (!series.markers) continue;
    for (std::size_t i = 0; i < series.x.size() && i < series.y.size(); ++i) {
      if (!std::isfinite(series.x[i]) || !std::isfinite(series.y[i])) continue;
      const long px = frame.pixel_x(series.x[i]), py = frame.pixel_y(series.y[i]);
      image.fill_rect(px - 3 * s, py - 3 * s, 6 * s + 1, 6 * s + 1, series.colour);
    }
  }

  // The legend, under the x axis label, where it hides no line.
  const LegendLayout legend = legend_layout(chart, frame.left, frame.right, scale);
  const long legend_top = frame.bottom + 2 * line + 8 * s;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const ChartSeries& series = chart.series[i];
    const long x = legend.x[i], y = legend_top + legend.row[i] * line;
    double dash_phase = 0;
    ChartFrame whole = frame;  // draw_segment clips to its frame: here the whole picture
    whole.left = 0;
    whole.top = 0;
    whole.right = long(chart.width) - 1;
    whole.bottom = long(chart.height) - 1;
    draw_segment(image, whole, double(x), double(y + 3 * s), double(x + 22 * s), double(y + 3 * s), series.colour,
                 series.dashed, dash_phase);
    render::draw_text(image, x + 28 * s, y, series.name, kInk, scale);
  }
  return image;
}

}  // namespace rtaccel::bench
