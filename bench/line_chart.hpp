// A line chart as a picture: the animation's trace speed against frame, one
// line per rebuild mode. Axes, ticks, labels and the legend are drawn into a
// render::Image with its rectangles and stroke font, so the chart needs
// nothing beyond what the heat maps already use (stb).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "rtaccel/render/image.hpp"

namespace rtaccel::bench {

struct ChartSeries {
  std::string name;  // the legend's label
  render::Rgb8 colour;
  bool dashed = false;
  std::vector<double> x, y;  // the points, joined in order; a non-finite y breaks the line
  bool markers = false;       // a filled square at every point (a series of one point shows only so)
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<ChartSeries> series;
  unsigned width = 800;
  unsigned height = 450;
  // The axes' ranges. Where min >= max they come from the data: x from its
  // smallest to its largest value, y from 0 to the largest value rounded up
  // to a tick.
  double x_min = 0, x_max = 0;
  double y_min = 0, y_max = 0;
};

// Where the plot area lies in the picture and how a data point maps onto it.
struct ChartFrame {
  long left = 0, top = 0, right = 0, bottom = 0;  // the plot area's pixel edges (inclusive)
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  double y_tick = 1;  // the step between y labels
  double to_x(double x) const;  // in pixels, unrounded
  double to_y(double y) const;
  long pixel_x(double x) const;  // the pixel a line through (x, y) covers
  long pixel_y(double y) const;
};

// The frame draw_line_chart uses for `chart`.
ChartFrame chart_frame(const LineChart& chart);

// The chart on a white background: axes with tick labels, the lines (two
// pixels wide), the title above and the legend below.
render::Image draw_line_chart(const LineChart& chart);

}  // namespace rtaccel::bench
