#include "bench/progress.hpp"

#include <unistd.h>

#include <cstdlib>
#include <ostream>

#include "bench/bench.hpp"

namespace rtaccel::bench {

void Progress::scene(std::size_t index, std::size_t count, const std::string& spec) {
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "[" + std::to_string(...).
  prefix_.assign(1, '[');
  prefix_.append(std::to_string(index + 1)).append(1, '/').append(std::to_string(count)).append("] ").append(spec);
}

void Progress::say(const std::string& accel, const std::string& phase) const {
  if (out_ != nullptr) *out_ << "bench: " << prefix_ << " | " << accel << " | " << phase << std::endl;
}

bool progress_wanted() {
  const char* ci = std::getenv("CI");
  if (ci != nullptr) return false;
  return ::isatty(STDERR_FILENO) == 1;
}

}  // namespace rtaccel::bench
