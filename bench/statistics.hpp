// The two summaries the bench takes of its figures.
#pragma once

#include <vector>

namespace rtaccel::bench {

// The middle value (the mean of the middle two for an even count); 0 when
// empty. Taken of the timed runs: one slow run, a page fault or a scheduler
// hiccup, does not move it.
double median(std::vector<double> values);

// exp(mean(log v)); 0 when empty or when any value is not positive. Taken of
// rates and ratios over the ray kinds, so that no one kind dominates.
double geometric_mean(const std::vector<double>& values);

}  // namespace rtaccel::bench
