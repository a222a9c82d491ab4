// A batch traced in traversal order (ray_order.hpp): the order computed
// once for the whole batch, then rays[order[i]] traced in ranges of it,
// each result written to its ray's own index. Tracing in place, with the
// next rays prefetched, measured faster than copying each range's rays
// next to each other and the results back (armadillo's shadow rays, one
// thread, 4-bit keys: 1.15x against 1.08x the input order's rate). A batch whose
// origins are one point keeps its input order. In either order the kernel
// traces runs of coherent rays as ray streams (wide_stream_kernel.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "../batch.hpp"
#include "ray_order.hpp"
#include "rtaccel/geometry.hpp"

namespace rtaccel::bvh {

// Batches smaller than this are traced in their own order: ordering costs
// a few passes over the batch, which a few rays do not repay.
inline constexpr std::size_t kOrderedBatchMinRays = 64;

// Rays per task of an ordered batch: neighbours in the order stay on one
// thread, and the threads' shares still balance.
inline constexpr std::size_t kOrderedRaysPerTask = 1024;

// The order and the sort's keys of one batch, kept by each thread for its
// next batch (fresh pages would cost a fault each, every batch). A batch
// that starts on a thread whose buffers are in use (a oneTBB worker that
// took another batch's task while waiting inside its own) gets buffers of
// its own.
struct OrderedBatchBuffers {
  std::vector<std::uint32_t> order;
  RayOrderScratch sort;
  bool in_use = false;
};

class OrderedBatchLease {
 public:
  OrderedBatchLease() {
    static thread_local OrderedBatchBuffers kept;
    if (!kept.in_use) buffers_ = &kept;
    buffers_->in_use = true;
  }
  ~OrderedBatchLease() {
    // Buffers past this many rays are given back: one huge batch must not
    // pin its memory to the thread for good.
    constexpr std::size_t kKeptRays = std::size_t(1) << 22;
    if (buffers_->order.capacity() > kKeptRays) *buffers_ = OrderedBatchBuffers{};
    buffers_->in_use = false;
  }
  OrderedBatchLease(const OrderedBatchLease&) = delete;
  OrderedBatchLease& operator=(const OrderedBatchLease&) = delete;
  OrderedBatchBuffers& operator*() const { return *buffers_; }

 private:
  OrderedBatchBuffers own_;
  OrderedBatchBuffers* buffers_ = &own_;
};

// Traces the batch on `threads` threads (0: all): trace(rays, results, n)
// traces a contiguous range in its own order, trace_ordered(rays, order,
// n, results) rays[order[i]] for i < n.
template <class Result, class Trace, class TraceOrdered>
void trace_ordered_batch(unsigned threads, std::span<const Ray> rays, Result* results, Trace&& trace,
                         TraceOrdered&& trace_ordered) {
  const std::size_t count = rays.size();
  // The order holds 32-bit indices: a larger batch keeps its own order.
  if (count < kOrderedBatchMinRays || count > std::numeric_limits<std::uint32_t>::max() || !ordering_pays(rays)) {
    detail::for_each_ray_parallel(threads, count, [&](std::size_t begin, std::size_t end) {
      trace(rays.data() + begin, results + begin, end - begin);
    });
    return;
  }
  OrderedBatchLease lease;
  OrderedBatchBuffers& buffers = *lease;
  buffers.order.resize(count);
  const bool parallel = threads != 1;
  detail::run_in_arena(threads, [&] {
    order_rays_for_traversal(rays, buffers.order.data(), parallel, buffers.sort);
    detail::for_each_range_in_arena(parallel, count, kOrderedRaysPerTask, [&](std::size_t begin, std::size_t end) {
      trace_ordered(rays.data(), buffers.order.data() + begin, end - begin, results);
    });
  });
}

}  // namespace rtaccel::bvh
