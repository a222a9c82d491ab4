// The closest-point walk compiled for AVX2, chosen at run time where the CPU
// has it. As in bvh/wide_kernel_avx2.cpp, only this file's functions are
// AVX2 code: the headers come first, for the baseline, and the walk lives in
// its own namespace. No FMA: the answers match the portable walk's.
#include "closest_point_includes.hpp"
#include "../isa_region.hpp"

#if RTACCEL_HAS_ISA_REGIONS

#define RTACCEL_KERNEL_AVX2 1
RTACCEL_BEGIN_AVX2_REGION

namespace rtaccel::closest_point::avx2 {

#include "closest_point_walk.hpp"

bool compiled() { return true; }

}  // namespace rtaccel::closest_point::avx2

RTACCEL_END_ISA_REGION

#else

namespace rtaccel::closest_point::avx2 {

bool compiled() { return false; }
void answer_in_order(const bvh::WideBvh<kWidth>&, std::span<const Vec3f>, std::span<const std::uint64_t>,
                     std::size_t, std::size_t, std::span<ClosestPoint>) {}
ClosestPoint answer_one(const bvh::WideBvh<kWidth>&, Vec3f) { return no_point(); }

}  // namespace rtaccel::closest_point::avx2

#endif
