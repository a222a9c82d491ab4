// The order in which the batch kernel traces a batch of rays: grouped by
// direction octant, then along a Morton curve through the batch's origins
// (or through its directions, when every origin is the same point). Rays
// next to each other in this order cross the same nodes in the same order,
// so one ray's misses warm the cache for the next, and coherent runs of
// them can walk the tree as a stream (wide_stream_kernel.hpp). Sorting rays
// for coherence before tracing them one by one: Fuetterling et al. 2015,
// "Accelerated single ray tracing for wide vector units"; Pharr et al. 1997
// and Boulos et al. 2008 sort secondary rays by origin and direction.
//
// Every ray is still traced on its own; the order changes the speed, never
// an answer.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rtaccel/geometry.hpp"

namespace rtaccel::bvh {

// Cells per axis of the curve: 6 bits per axis (64^3 cells, about one ray
// per cell in a 512 x 512 batch) and the 3 octant bits make a 21-bit key,
// sorted in two counting passes; within a cell the rays keep their input
// order. On armadillo's shadow rays (one thread) the order traced 1.25x
// faster than the input order, tracing time alone, with 6 bits and with 4
// (one pass); with the sort counted, 1.13x (6 bits) and 1.15x (4 bits),
// the same within this machine's noise. An earlier run had 6 bits well
// ahead (1.5x against 1.37x, tracing alone), which later runs did not
// repeat.
inline constexpr int kRayOrderBitsPerAxis = 6;

// The octant of a direction: bit 0 set for a negative x, 1 for y, 2 for z.
inline int direction_octant(const Vec3f& dir) {
  return (std::signbit(dir.x) ? 1 : 0) | (std::signbit(dir.y) ? 2 : 0) | (std::signbit(dir.z) ? 4 : 0);
}

// Whether ordering pays for this batch: not when the origins are one point
// (a pinhole camera's rays), whose input order is already as coherent as
// the curve's (ordering armadillo's camera rays by direction made the batch
// 1.5x slower). Looks at a sample of the rays.
bool ordering_pays(std::span<const Ray> rays);

// Writes a permutation of [0, rays.size()) into order[0, rays.size()):
// rays[order[0]] is traced first. Stable (rays of equal keys keep their
// input order). `parallel`: spread the sort over the current oneTBB arena
// (call it inside the batch's arena); otherwise it runs on the calling
// thread. A ray with a NaN or infinite component gets some key; the
// traversal rejects it later.
// `scratch` holds the sort's keys; kept from one batch to the next, it saves
// the page faults of fresh memory.
struct RayOrderScratch {
  std::vector<std::uint32_t> keys, first_pass;
};
void order_rays_for_traversal(std::span<const Ray> rays, std::uint32_t* order, bool parallel,
                              RayOrderScratch& scratch);

}  // namespace rtaccel::bvh
