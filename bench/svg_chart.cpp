#include "bench/svg_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "bench/number_format.hpp"

namespace rtaccel::bench {

namespace {

constexpr int kLeft = 70, kRight = 20, kTop = 36, kLegendRow = 18;

// About five round steps from 0 (or lo) to hi.
double tick_step(double span) {
  if (!(span > 0)) return 1;
  const double raw = span / 5, power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * power) return m * power;
  return 10 * power;
}

std::string number(double value) { return significant(value); }
// A pixel coordinate for an attribute (no thousands separators).
std::string coordinate(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", value);
  return text;
}

// The title, the legend (below the plot) and the opening tag; the plot
// spans [kLeft, width - kRight] x [kTop, bottom].
std::string open_svg(unsigned width, unsigned height, const std::string& title) {
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << ' ' << height << "\" font-family=\"sans-serif\" font-size=\"12\">"
      << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>"
      << "<text x=\"" << width / 2 << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" << html_escape(title)
      << "</text>";
  return out.str();
}

void legend(std::ostringstream& out, const std::vector<std::string>& names, const std::vector<std::string>& colours,
            const std::vector<bool>& dashed, unsigned width, int top) {
  int x = kLeft, y = top;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const int item = 40 + 7 * int(names[i].size());
    if (x + item > int(width) - kRight) {
      x = kLeft;
      y += kLegendRow;
    }
    out << "<line x1=\"" << x << "\" y1=\"" << y - 4 << "\" x2=\"" << x + 24 << "\" y2=\"" << y - 4 << "\" stroke=\""
        << colours[i] << "\" stroke-width=\"4\"" << (dashed[i] ? " stroke-dasharray=\"6 4\"" : "") << "/>"
        << "<text x=\"" << x + 30 << "\" y=\"" << y << "\">" << html_escape(names[i]) << "</text>";
    x += item;
  }
}

int legend_rows(const std::vector<std::string>& names, unsigned width) {
  int rows = 1, x = kLeft;
  for (const std::string& name : names) {
    const int item = 40 + 7 * int(name.size());
    if (x + item > int(width) - kRight) {
      x = kLeft;
      ++rows;
    }
    x += item;
  }
  return rows;
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string css_colour(render::Rgb8 colour) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", colour.r, colour.g, colour.b);
  return text;
}

render::Rgb8 series_colour(std::size_t index) {
  static const render::Rgb8 palette[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                                         {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                                         {188, 189, 34},  {23, 190, 207}};
  return palette[index % std::size(palette)];
}

std::string svg_line_chart(const LineChart& chart) {
  std::vector<std::string> names, colours;
  std::vector<bool> dashed;
  for (const ChartSeries& series : chart.series) {
    names.push_back(series.name);
    colours.push_back(css_colour(series.colour));
    dashed.push_back(series.dashed);
  }
  const int rows = legend_rows(names, chart.width);
  const int bottom = int(chart.height) - 44 - rows * kLegendRow, right = int(chart.width) - kRight;
  double x_min = chart.x_min, x_max = chart.x_max, y_min = chart.y_min, y_max = chart.y_max;
  if (!(x_min < x_max)) {
    x_min = INFINITY, x_max = -INFINITY;
    for (const ChartSeries& series : chart.series)
      for (const double x : series.x) x_min = std::min(x_min, x), x_max = std::max(x_max, x);
    if (!(x_min < x_max)) x_min = 0, x_max = std::isfinite(x_max) && x_max > 0 ? x_max * 2 : 1;
  }
  if (!(y_min < y_max)) {
    y_min = 0, y_max = 0;
    for (const ChartSeries& series : chart.series)
      for (const double y : series.y)
        if (std::isfinite(y)) y_max = std::max(y_max, y);
    const double step = tick_step(y_max);
    y_max = y_max > 0 ? std::ceil(y_max / step) * step : 1;
  }
  const auto px = [&](double x) { return kLeft + (x - x_min) / (x_max - x_min) * (right - kLeft); };
  const auto py = [&](double y) { return bottom - (y - y_min) / (y_max - y_min) * (bottom - kTop); };
  std::ostringstream out;
  out << open_svg(chart.width, chart.height, chart.title);
  const double y_step = tick_step(y_max - y_min), x_step = tick_step(x_max - x_min);
  for (double y = y_min; y <= y_max + y_step * 1e-9; y += y_step)
    out << "<line x1=\"" << kLeft << "\" y1=\"" << py(y) << "\" x2=\"" << right << "\" y2=\"" << py(y)
        << "\" stroke=\"#ddd\"/><text x=\"" << kLeft - 6 << "\" y=\"" << py(y) + 4 << "\" text-anchor=\"end\">"
        << number(y) << "</text>";
  for (double x = std::ceil(x_min / x_step) * x_step; x <= x_max + x_step * 1e-9; x += x_step)
    out << "<text x=\"" << px(x) << "\" y=\"" << bottom + 16 << "\" text-anchor=\"middle\">" << number(x)
        << "</text>";
  out << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << right - kLeft << "\" height=\""
      << bottom - kTop << "\" fill=\"none\" stroke=\"#444\"/>";
  out << "<text x=\"" << (kLeft + right) / 2 << "\" y=\"" << bottom + 32 << "\" text-anchor=\"middle\">"
      << html_escape(chart.x_label) << "</text>";
  out << "<text transform=\"translate(16 " << (kTop + bottom) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << html_escape(chart.y_label) << "</text>";
  for (std::size_t s = 0; s < chart.series.size(); ++s) {
    const ChartSeries& series = chart.series[s];
    std::string points;
    for (std::size_t i = 0; i < series.x.size() && i < series.y.size(); ++i) {
      if (!std::isfinite(series.y[i])) continue;
      points += coordinate(px(series.x[i])) + "," + coordinate(py(series.y[i])) + " ";
      if (series.markers)
        out << "<rect x=\"" << px(series.x[i]) - 5 << "\" y=\"" << py(series.y[i]) - 5
            << "\" width=\"10\" height=\"10\" fill=\"" << colours[s] << "\"/>";
    }
    if (series.x.size() > 1)
      out << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\"" << colours[s] << "\" stroke-width=\"2\""
          << (series.dashed ? " stroke-dasharray=\"6 4\"" : "") << "/>";
  }
  legend(out, names, colours, dashed, chart.width, bottom + 52);
  out << "</svg>";
  return out.str();
}

std::string svg_bar_chart(const BarChart& chart) {
  std::vector<std::string> colours;
  for (const render::Rgb8& colour : chart.colours) colours.push_back(css_colour(colour));
  const int rows = legend_rows(chart.series, chart.width);
  const int bottom = int(chart.height) - 44 - rows * kLegendRow, right = int(chart.width) - kRight;
  double lo = INFINITY, hi = 0;
  for (const auto& series : chart.values)
    for (const double v : series)
      if (std::isfinite(v) && v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(hi > 0)) lo = 1, hi = 1;
  std::ostringstream out;
  out << open_svg(chart.width, chart.height, chart.title);
  double y_min = 0, y_max = 0;
  if (chart.log_scale) {
    y_min = std::floor(std::log10(lo)), y_max = std::ceil(std::log10(hi));
    if (!(y_min < y_max)) y_max = y_min + 1;
  } else {
    const double step = tick_step(hi);
    y_max = std::ceil(hi / step) * step;
  }
  const auto level = [&](double v) { return chart.log_scale ? std::log10(v) : v; };
  const auto py = [&](double v) { return bottom - (level(v) - y_min) / (y_max - y_min) * (bottom - kTop); };
  if (chart.log_scale) {
    for (double e = y_min; e <= y_max; e += 1)
      out << "<line x1=\"" << kLeft << "\" y1=\"" << py(std::pow(10.0, e)) << "\" x2=\"" << right << "\" y2=\""
          << py(std::pow(10.0, e)) << "\" stroke=\"#ddd\"/><text x=\"" << kLeft - 6 << "\" y=\""
          << py(std::pow(10.0, e)) + 4 << "\" text-anchor=\"end\">" << number(std::pow(10.0, e)) << "</text>";
  } else {
    const double step = tick_step(y_max);
    for (double v = 0; v <= y_max + step * 1e-9; v += step)
      out << "<line x1=\"" << kLeft << "\" y1=\"" << bottom - v / y_max * (bottom - kTop) << "\" x2=\"" << right
          << "\" y2=\"" << bottom - v / y_max * (bottom - kTop) << "\" stroke=\"#ddd\"/><text x=\"" << kLeft - 6
          << "\" y=\"" << bottom - v / y_max * (bottom - kTop) + 4 << "\" text-anchor=\"end\">" << number(v)
          << "</text>";
  }
  const double group_width = double(right - kLeft) / double(std::max<std::size_t>(1, chart.groups.size()));
  const double bar = group_width * 0.8 / double(std::max<std::size_t>(1, chart.series.size()));
  for (std::size_t g = 0; g < chart.groups.size(); ++g) {
    const double x0 = kLeft + g * group_width + group_width * 0.1;
    out << "<text x=\"" << x0 + group_width * 0.4 << "\" y=\"" << bottom + 16 << "\" text-anchor=\"middle\">"
        << html_escape(chart.groups[g]) << "</text>";
    for (std::size_t s = 0; s < chart.series.size(); ++s) {
      const double v = g < chart.values[s].size() ? chart.values[s][g] : 0;
      if (!(std::isfinite(v) && v > 0)) continue;
      const double top = std::max<double>(kTop, py(v));
      out << "<rect x=\"" << x0 + s * bar << "\" y=\"" << top << "\" width=\"" << bar * 0.9 << "\" height=\""
          << std::max(0.0, bottom - top) << "\" fill=\"" << colours[s] << "\"><title>" << html_escape(chart.series[s])
          << ", " << html_escape(chart.groups[g]) << ": " << number(v) << "</title></rect>";
    }
  }
  out << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << right - kLeft << "\" height=\""
      << bottom - kTop << "\" fill=\"none\" stroke=\"#444\"/>";
  out << "<text transform=\"translate(16 " << (kTop + bottom) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << html_escape(chart.y_label) << "</text>";
  legend(out, chart.series, colours, std::vector<bool>(chart.series.size(), false), chart.width, bottom + 40);
  out << "</svg>";
  return out.str();
}

}  // namespace rtaccel::bench
