// Charts as inline SVG for report.html: the LineChart of line_chart.hpp
// (lines, dashes, markers) and grouped bar charts. Text is escaped; nothing
// is fetched, so the page stands alone.
#pragma once

#include <string>
#include <vector>

#include "bench/line_chart.hpp"
#include "rtaccel/render/image.hpp"

namespace rtaccel::bench {

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> groups;        // along x
  std::vector<std::string> series;        // one bar per group each, in the legend
  std::vector<render::Rgb8> colours;      // per series
  std::vector<std::vector<double>> values;  // [series][group]; a non-finite or non-positive value draws no bar
  bool log_scale = false;                 // y on powers of ten (for values spanning orders of magnitude)
  unsigned width = 800, height = 380;
};

std::string svg_line_chart(const LineChart& chart);
std::string svg_bar_chart(const BarChart& chart);
// Text for HTML and SVG: & < > " escaped.
std::string html_escape(const std::string& text);
// A colour as #rrggbb; the report's series colours, cycled.
std::string css_colour(render::Rgb8 colour);
render::Rgb8 series_colour(std::size_t index);

}  // namespace rtaccel::bench
