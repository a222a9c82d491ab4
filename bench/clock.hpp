// The bench's wall clock: every time it reports is steady_clock milliseconds.
#pragma once

#include <chrono>

namespace rtaccel::bench {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace rtaccel::bench
