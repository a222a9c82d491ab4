// The machine and build a bench ran on, for bench.json (not installed).
#pragma once

#include <string>

#include "bench/bench.hpp"

namespace rtaccel::bench {

// bench.json's "machine": CPU model and cores, thread count, OS, compiler,
// build type and flags, library versions.
Json machine_json(unsigned threads);

// The 1-minute load average from /proc/loadavg (runnable processes, ours
// included), or null where there is none: how shared the machine was while
// the figures were taken.
Json load_average();

// The current time as "2026-01-31T12:00:00Z".
std::string utc_timestamp();

}  // namespace rtaccel::bench
