#include "bench/number_format.hpp"

#include <cmath>
#include <cstddef>
#include <cstdio>

namespace rtaccel::bench {
namespace {

std::string printf_string(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

}  // namespace

std::string with_commas(std::uint64_t value) {
  const std::string digits = std::to_string(value);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i != 0 && (digits.size() - i) % 3 == 0) out.push_back(',');
    out.push_back(digits[i]);
  }
  return out;
}

std::string significant(double value) {
  if (!std::isfinite(value)) return "-";
  const double magnitude = std::fabs(value);
  if (magnitude == 0) return "0";
  if (magnitude < 0.001) return printf_string("%.2g", value);
  if (magnitude < 0.01) return printf_string("%.4f", value);
  if (magnitude < 0.1) return printf_string("%.3f", value);
  if (magnitude < 10) return printf_string("%.2f", value);
  if (magnitude < 100) return printf_string("%.1f", value);
  return with_commas(std::uint64_t(std::llround(value)));
}

std::string ratio_text(const Json& value) {
  if (!value.is_number()) return "-";
  return significant(value.get<double>()) + "x";
}

double number_or_zero(const Json& value) { return value.is_number() ? value.get<double>() : 0.0; }

}  // namespace rtaccel::bench
