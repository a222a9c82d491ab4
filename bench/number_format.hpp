// Numbers as the terminal tables and report.md print them.
#pragma once

#include <cstdint>
#include <string>

#include "bench/bench.hpp"

namespace rtaccel::bench {

// 1234567 -> "1,234,567".
std::string with_commas(std::uint64_t value);

// Three significant figures or so ("0.0016", "2.10", "83.5", "1,733"); "-"
// when not finite.
std::string significant(double value);

// "2.10x"; "-" when the value is not a number (null: no such reference).
std::string ratio_text(const Json& value);

// The value, or 0 when it is not a number (a figure missing from the JSON).
double number_or_zero(const Json& value);

}  // namespace rtaccel::bench
