// The closest-point walk at the build's baseline (SSE2 on x86-64).
#include "closest_point_includes.hpp"

namespace rtaccel::closest_point::portable {

#include "closest_point_walk.hpp"

}  // namespace rtaccel::closest_point::portable
