// The chart writer on known data: the frame's mapping, a pixel of each line
// where the mapping puts it, the background elsewhere, ranges from the data.
#include <gtest/gtest.h>

#include <cmath>

#include "bench/line_chart.hpp"

namespace {

namespace bench = rtaccel::bench;
using rtaccel::render::Rgb8;

constexpr Rgb8 kRed{200, 0, 0};
constexpr Rgb8 kBlue{0, 0, 200};
constexpr Rgb8 kWhite{255, 255, 255};

bench::LineChart known_chart() {
  bench::LineChart chart;
  chart.width = 400;
  chart.height = 300;
  chart.x_min = 0;
  chart.x_max = 10;
  chart.y_min = 0;
  chart.y_max = 10;
  chart.series.push_back({"rising", kRed, false, {0, 10}, {0, 10}});
  chart.series.push_back({"flat", kBlue, false, {0, 10}, {2, 2}});
  return chart;
}

TEST(LineChart, DrawsTheLinesWhereTheFrameMapsThem) {
  const bench::LineChart chart = known_chart();
  const bench::ChartFrame frame = bench::chart_frame(chart);
  ASSERT_LT(frame.left, frame.right);
  ASSERT_LT(frame.top, frame.bottom);
  EXPECT_EQ(frame.pixel_x(0), frame.left);
  EXPECT_EQ(frame.pixel_x(10), frame.right);
  EXPECT_EQ(frame.pixel_y(0), frame.bottom);
  EXPECT_EQ(frame.pixel_y(10), frame.top);
  const rtaccel::render::Image image = bench::draw_line_chart(chart);
  ASSERT_EQ(image.width(), 400u);
  ASSERT_EQ(image.height(), 300u);
  // The rising line through (3, 3), the flat one through (7, 2).
  EXPECT_EQ(image.at(unsigned(frame.pixel_x(3)), unsigned(frame.pixel_y(3))), kRed);
  EXPECT_EQ(image.at(unsigned(frame.pixel_x(7)), unsigned(frame.pixel_y(2))), kBlue);
  // Off both lines: background (or a light grid line).
  const Rgb8 empty = image.at(unsigned(frame.pixel_x(8)), unsigned(frame.pixel_y(5)));
  EXPECT_NE(empty, kRed);
  EXPECT_NE(empty, kBlue);
  EXPECT_EQ(image.at(0, image.height() - 1), kWhite);
}

TEST(LineChart, RangesFromTheDataStartAtZeroAndEndOnATick) {
  bench::LineChart chart;
  chart.series.push_back({"a", kRed, true, {1, 2, 3}, {4.0, 7.3, NAN}});
  const bench::ChartFrame frame = bench::chart_frame(chart);
  EXPECT_DOUBLE_EQ(frame.x_min, 1);
  EXPECT_DOUBLE_EQ(frame.x_max, 3);
  EXPECT_DOUBLE_EQ(frame.y_min, 0);
  EXPECT_GE(frame.y_max, 7.3);
  EXPECT_NEAR(std::fmod(frame.y_max, frame.y_tick), 0.0, 1e-9);
  EXPECT_FALSE(bench::draw_line_chart(chart).empty());
}

}  // namespace
