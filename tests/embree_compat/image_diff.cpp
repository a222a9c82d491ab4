// rtaccel_image_diff: how far a tutorial's picture rendered on rtaccel's
// libembree3 is from the one real Embree rendered.
//
//   rtaccel_image_diff REFERENCE.tga CANDIDATE.tga [--tolerance T]
//                      [--max-differing-percent P] [--max-channel-diff M]
//                      [--diff-image OUT.tga]
//
// Prints one line of key=value figures (for scripts and the report):
//   width height pixels differing differing_percent max_channel_diff mean_channel_diff
// A pixel "differs" when any of its channels differs by more than T (default 0).
// Exit status: 0 within the limits given, 1 over a limit or different sizes,
// 2 on a usage or file error. Without limits it only measures (status 0).
//
// Embree's own `--compare` re-renders the scene and reports a single error
// score; the issue asks for pixels differing and the largest difference, and
// the reference here is rendered by real Embree in the same run, so this tool
// reads both files instead.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <string_view>

#include "tga_image.hpp"

namespace {

using rtaccel_compat::RgbImage;

struct Options {
  std::string reference;
  std::string candidate;
  int tolerance = 0;
  std::optional<double> max_differing_percent;
  std::optional<int> max_channel_diff;
  std::string diff_image;
};

struct Figures {
  std::size_t pixels = 0;
  std::size_t differing = 0;
  int max_channel_diff = 0;
  double mean_channel_diff = 0.0;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "rtaccel_image_diff: %s\n"
               "usage: rtaccel_image_diff REFERENCE.tga CANDIDATE.tga [--tolerance T]\n"
               "       [--max-differing-percent P] [--max-channel-diff M] [--diff-image OUT.tga]\n",
               why.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options options;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(std::string(arg) + " needs a value");
      return argv[++i];
    };
    try {
      if (arg == "--tolerance") {
        options.tolerance = std::stoi(value());
      } else if (arg == "--max-differing-percent") {
        options.max_differing_percent = std::stod(value());
      } else if (arg == "--max-channel-diff") {
        options.max_channel_diff = std::stoi(value());
      } else if (arg == "--diff-image") {
        options.diff_image = value();
      } else if (arg.starts_with("--")) {
        usage("unknown option " + std::string(arg));
      } else if (positional == 0) {
        options.reference = arg;
        ++positional;
      } else if (positional == 1) {
        options.candidate = arg;
        ++positional;
      } else {
        usage("too many files");
      }
    } catch (const std::logic_error&) {  // stoi/stod: not a number
      usage("bad number after " + std::string(arg));
    }
  }
  if (positional != 2) usage("two images are needed");
  return options;
}

// The difference picture: each channel's absolute difference, scaled up so a
// one-step difference is visible, on a dark copy of the reference.
Figures compare(const RgbImage& reference, const RgbImage& candidate, int tolerance, RgbImage* diff) {
  Figures figures;
  figures.pixels = static_cast<std::size_t>(reference.width) * static_cast<std::size_t>(reference.height);
  if (diff != nullptr) *diff = reference;
  double sum = 0.0;
  for (std::size_t p = 0; p < figures.pixels; ++p) {
    int pixel_max = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const int d = std::abs(int{reference.rgb[p * 3 + c]} - int{candidate.rgb[p * 3 + c]});
      pixel_max = std::max(pixel_max, d);
      sum += d;
      if (diff != nullptr) {
        const int shown = d == 0 ? reference.rgb[p * 3 + c] / 4 : std::min(255, 64 + d * 8);
        diff->rgb[p * 3 + c] = static_cast<std::uint8_t>(shown);
      }
    }
    figures.max_channel_diff = std::max(figures.max_channel_diff, pixel_max);
    if (pixel_max > tolerance) ++figures.differing;
  }
  figures.mean_channel_diff = figures.pixels == 0 ? 0.0 : sum / (3.0 * static_cast<double>(figures.pixels));
  return figures;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  try {
    const RgbImage reference = rtaccel_compat::read_tga(options.reference);
    const RgbImage candidate = rtaccel_compat::read_tga(options.candidate);
    if (reference.width != candidate.width || reference.height != candidate.height) {
      std::printf("size_mismatch reference=%dx%d candidate=%dx%d\n", reference.width, reference.height,
                  candidate.width, candidate.height);
      return 1;
    }
    RgbImage diff;
    const Figures f = compare(reference, candidate, options.tolerance, options.diff_image.empty() ? nullptr : &diff);
    const double percent =
        f.pixels == 0 ? 0.0 : 100.0 * static_cast<double>(f.differing) / static_cast<double>(f.pixels);
    std::printf("width=%d height=%d pixels=%zu differing=%zu differing_percent=%.4f max_channel_diff=%d "
                "mean_channel_diff=%.4f\n",
                reference.width, reference.height, f.pixels, f.differing, percent, f.max_channel_diff,
                f.mean_channel_diff);
    if (!options.diff_image.empty()) rtaccel_compat::write_tga(diff, options.diff_image);

    bool within = true;
    if (options.max_differing_percent && percent > *options.max_differing_percent) {
      std::printf("over limit: %.4f%% of pixels differ by more than %d (limit %.4f%%)\n", percent, options.tolerance,
                  *options.max_differing_percent);
      within = false;
    }
    if (options.max_channel_diff && f.max_channel_diff > *options.max_channel_diff) {
      std::printf("over limit: a channel differs by %d (limit %d)\n", f.max_channel_diff, *options.max_channel_diff);
      within = false;
    }
    return within ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rtaccel_image_diff: %s\n", e.what());
    return 2;
  }
}
