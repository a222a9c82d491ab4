// report.html: self-contained (no script, nothing fetched), every chart
// and picture in it, and, where Debian's chromium is installed, drawn: a
// headless screenshot is not blank, shows the charts' colours and the page
// logs no errors.
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bench/bench.hpp"

namespace {

namespace bench = rtaccel::bench;

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++count;
  return count;
}

std::filesystem::path chromium() {
  for (const char* path : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (std::filesystem::exists(path)) return path;
  return {};
}

class HtmlReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("rtaccel_html_report_" + std::to_string(::getpid())));
    std::filesystem::remove_all(*dir_);
    bench::BenchConfig config;
    config.scenes = {"uniform:2000", "sphere:10"};
    config.accels = {"naive", "bvh-sah", "bvh8", "bvh8-compact"};
    config.width = 48;
    config.height = 32;
    config.repeat = 1;
    config.threads = 2;
    config.out_dir = *dir_;
    config.goal.enabled = false;
    config.animation.enabled = false;
    config.builders.enabled = true;
    config.builders.threads = {1};
    config.builders.repeat = 1;
    bench::run_bench(config);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::filesystem::path* dir_;
};
std::filesystem::path* HtmlReport::dir_ = nullptr;

TEST_F(HtmlReport, StandsAloneWithEveryChartAndPicture) {
  const std::string html = read_file(*dir_ / "report.html");
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(occurrences(html, "<script"), 0u);
  // Nothing fetched: every source is inline data, every link one of its own
  // sections (the SVG namespace is a name, not a fetch).
  for (std::size_t at = html.find("src="); at != std::string::npos; at = html.find("src=", at + 1))
    EXPECT_EQ(html.compare(at, 10, "src=\"data:"), 0) << html.substr(at, 40);
  for (std::size_t at = html.find("href="); at != std::string::npos; at = html.find("href=", at + 1))
    EXPECT_EQ(html.compare(at, 7, "href=\"#"), 0) << html.substr(at, 40);
  // Per scene: throughput, build against trace, bytes; one Pareto chart per builders entry.
  EXPECT_EQ(occurrences(html, "<svg"), 2u * 3u + 2u);
  // Per scene: the shaded picture and a heat map per structure but naive (the bench draws none for it).
  EXPECT_EQ(occurrences(html, "data:image/png;base64,"), 2u * (1u + 3u));
  for (const char* name : {"bvh8-compact", "bvh-sah", "throughput per structure and ray kind", "bytes per triangle"})
    EXPECT_NE(html.find(name), std::string::npos) << name;
  EXPECT_EQ(occurrences(html, "<table>"), occurrences(html, "</table>"));
  EXPECT_EQ(occurrences(html, "<svg"), occurrences(html, "</svg>"));
}

TEST_F(HtmlReport, HeadlessChromiumDrawsIt) {
  const std::filesystem::path browser = chromium();
  if (browser.empty()) GTEST_SKIP() << "chromium is not installed (optional: apt-get install chromium)";
  const std::filesystem::path shot = *dir_ / "screenshot.png", log = *dir_ / "chromium.log";
  const std::string command = browser.string() +
                              " --headless --no-sandbox --disable-gpu --hide-scrollbars --enable-logging=stderr "
                              "--window-size=1200,1600 --screenshot=" + shot.string() + " file://" +
                              (*dir_ / "report.html").string() + " > " + log.string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << read_file(log);
  int w = 0, h = 0, n = 0;
  unsigned char* pixels = stbi_load(shot.string().c_str(), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr) << "no screenshot: " << read_file(log);
  EXPECT_EQ(w, 1200);
  EXPECT_EQ(h, 1600);
  std::size_t inked = 0, first_series = 0;
  for (int i = 0; i < w * h; ++i) {
    const unsigned char* p = pixels + 3 * i;
    inked += p[0] < 200 || p[1] < 200 || p[2] < 200;
    // The first series' blue (#1f77b4): naive's bars in the throughput chart, the bytes chart's bars.
    first_series += p[0] == 31 && p[1] == 119 && p[2] == 180;
  }
  stbi_image_free(pixels);
  EXPECT_GT(inked, std::size_t(w * h / 50)) << "the page looks blank";
  EXPECT_GT(first_series, 500u) << "no chart bars drawn";
  const std::string messages = read_file(log);
  EXPECT_EQ(messages.find("Uncaught"), std::string::npos) << messages;
  EXPECT_EQ(messages.find("CONSOLE(") , std::string::npos) << messages;
}

}  // namespace
