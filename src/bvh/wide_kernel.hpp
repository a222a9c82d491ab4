// The wide-BVH traversal kernel: SIMD child-box tests, nearest-first
// descent, four-triangle SIMD leaf tests. Included once per instruction set
// inside its own namespace (wide_kernel_portable.cpp, wide_kernel_avx2.cpp),
// so the two compilations never share a symbol; the headers it relies on are
// included before that namespace opens, compiled for the baseline.
//
// Answers are the scalar structures' to the bit: the same slab test (Ize
// 2013, with the same cull margins), the same watertight arithmetic in the
// same order (lanes whose edge functions need the double path take the
// scalar test), and the same preference among equal distances.
#pragma once
// (no includes: see above)

#include "wide_simd.hpp"

template <int Width>
struct BoxRay {
  using F = typename Lanes<Width>::F;
  F org_x, org_y, org_z, inv_x, inv_y, inv_z;
  int near_x, near_y, near_z, far_x, far_y, far_z;  // rows of WideNode::bounds

  [[gnu::always_inline]] explicit BoxRay(const Ray& ray) {
    const BoxTestRay scalar(ray);  // the same reciprocals and octant
    org_x = splat<F>(scalar.org.x), org_y = splat<F>(scalar.org.y), org_z = splat<F>(scalar.org.z);
    inv_x = splat<F>(scalar.inv_dir.x), inv_y = splat<F>(scalar.inv_dir.y), inv_z = splat<F>(scalar.inv_dir.z);
    near_x = scalar.near_x, near_y = scalar.near_y, near_z = scalar.near_z;
    far_x = scalar.far_x, far_y = scalar.far_y, far_z = scalar.far_z;
  }
};

// intersect_box of ray_box.hpp on every child at once; returns the mask of
// children the interval [cull_tmin, cull_tmax] reaches, their entries in `entry`.
//
// Ize's margin makes the slab test conservative. For a ray with tmin >= 0
// every entry is >= 0, and the margin is applied as one multiply on the
// entry, entry * (1 - 2^-20) <= exit, instead of exit + |exit| * 2 gamma(3)
// (an and, a multiply and an add on the critical path): rounding puts the
// computed entry at most gamma(3) above the exact one and the computed exit
// at most gamma(3) below, and 2^-20 exceeds 2 gamma(3) plus the multiply's
// own rounding. Rays with tmin < 0 have negative entries, which that
// product would raise, and keep the additive form.
inline constexpr float kEntryShrink = 1.0f - 0x1p-20f;

// kOctant: the ray's direction signs (bit 0 x, 1 y, 2 z) as a constant, so
// that the near and far rows are fixed offsets and the walk keeps no row
// indices in registers; -1 reads them from the BoxRay.
template <int kOctant>
struct SlabRows {
  static int near_x(const auto& ray) { return kOctant < 0 ? ray.near_x : (kOctant & 1 ? 3 : 0); }
  static int near_y(const auto& ray) { return kOctant < 0 ? ray.near_y : (kOctant & 2 ? 4 : 1); }
  static int near_z(const auto& ray) { return kOctant < 0 ? ray.near_z : (kOctant & 4 ? 5 : 2); }
  static int far_x(const auto& ray) { return kOctant < 0 ? ray.far_x : (kOctant & 1 ? 0 : 3); }
  static int far_y(const auto& ray) { return kOctant < 0 ? ray.far_y : (kOctant & 2 ? 1 : 4); }
  static int far_z(const auto& ray) { return kOctant < 0 ? ray.far_z : (kOctant & 4 ? 2 : 5); }
};

template <int Width, bool kNonNegativeEntry, int kOctant>
[[gnu::always_inline]] inline unsigned intersect_children(const WideNode<Width>& node, const BoxRay<Width>& ray,
                                                          typename Lanes<Width>::F cull_tmin,
                                                          typename Lanes<Width>::F cull_tmax,
                                                          typename Lanes<Width>::F& entry) {
  using F = typename Lanes<Width>::F;
  using Rows = SlabRows<kOctant>;
  const F near_x = (load<F>(node.bounds[Rows::near_x(ray)]) - ray.org_x) * ray.inv_x;
  const F near_y = (load<F>(node.bounds[Rows::near_y(ray)]) - ray.org_y) * ray.inv_y;
  const F near_z = (load<F>(node.bounds[Rows::near_z(ray)]) - ray.org_z) * ray.inv_z;
  const F far_x = (load<F>(node.bounds[Rows::far_x(ray)]) - ray.org_x) * ray.inv_x;
  const F far_y = (load<F>(node.bounds[Rows::far_y(ray)]) - ray.org_y) * ray.inv_y;
  const F far_z = (load<F>(node.bounds[Rows::far_z(ray)]) - ray.org_z) * ray.inv_z;
  const F t_entry = max_keep(near_z, max_keep(near_y, max_keep(near_x, cull_tmin)));
  const F t_exit = min_keep(far_z, min_keep(far_y, min_keep(far_x, cull_tmax)));
  entry = t_entry;
  if constexpr (kNonNegativeEntry) {
    return mask_bits(t_entry * splat<F>(kEntryShrink) <= t_exit);
  } else {
    return mask_bits(t_entry <= t_exit + absolute(t_exit) * splat<F>(kRobustFarMargin));
  }
}

#include "wide_leaf_kernel.hpp"

// Starts loading every child the ray entered as soon as the box test
// knows them, so that the miss on the next node or pack overlaps the
// ordering work instead of following it: on incoherent rays the walk waits
// on these misses more than it computes.
template <int Width, WideLeaves kLeaves>
[[gnu::always_inline]] inline void prefetch_children(const WideBvh<Width>& bvh, const WideNode<Width>& node,
                                                     unsigned mask) {
  for (; mask != 0; mask &= mask - 1) {
    const std::uint32_t ref = node.child[__builtin_ctz(mask)];
    const char* line = ChildRef::is_leaf(ref) ? leaf_address<Width, kLeaves>(bvh, ChildRef::first_pack(ref))
                                              : reinterpret_cast<const char*>(bvh.blocks.data() + ref);
    __builtin_prefetch(line);
    __builtin_prefetch(line + 64);
    __builtin_prefetch(line + 128);
    __builtin_prefetch(line + 192);  // a node's child references; a pack's successor
  }
}

struct PendingChild {
  std::uint32_t ref;
  float entry;
};

// The children in `mask` (two or more) by descending entry, so that
// hits[count - 1] is the nearest; returns count.
template <int Width>
[[gnu::always_inline]] inline int sort_by_entry(const WideNode<Width>& node, unsigned mask,
                                                typename Lanes<Width>::F entry, PendingChild* hits) {
  const int first = __builtin_ctz(mask);
  mask &= mask - 1;
  const int second = __builtin_ctz(mask);
  mask &= mask - 1;
  // Two children, the common case, without a loop.
  PendingChild a{node.child[first], entry[first]}, b{node.child[second], entry[second]};
  if (a.entry < b.entry) std::swap(a, b);
  hits[0] = a;
  hits[1] = b;
  int count = 2;
  for (; mask != 0; mask &= mask - 1) {
    const int slot = __builtin_ctz(mask);
    const PendingChild child{node.child[slot], entry[slot]};
    int position = count++;
    while (position > 0 && hits[position - 1].entry < child.entry) {
      hits[position] = hits[position - 1];
      --position;
    }
    hits[position] = child;
  }
  return count;
}

// Closest hit: children visited nearest entry first; pending ones carry their
// entry distance and are dropped when a closer hit has been found.
template <int Width, WideLeaves kLeaves, class Test, bool kNonNegativeEntry, int kOctant, class Counters, class Filter = AcceptEveryHit>
Hit walk_closest(const WideBvh<Width>& bvh, const Ray& input, Counters& counters, const Filter& filter = {}) {
  using F = typename Lanes<Width>::F;
  const TraceableRay traced(input);
  const Ray& ray = traced.ray;
  Hit hit;
  if (bvh.empty() || is_degenerate_ray(ray)) return hit;
  const BoxRay<Width> box_ray(ray);
  const LeafTester<Test> leaf_tester(ray);
  float tmax = ray.tmax;
  const F cull_tmin = splat<F>(widen_lower(ray.tmin));
  float cull_tmax = widen_upper(tmax);

  PendingChild stack[kWideStackLevels * (Width - 1) + 1];
  int stack_size = 0;
  std::uint32_t ref = 0;
  for (;;) {
    if (!ChildRef::is_leaf(ref)) {
      counters.visit_node();
      const WideNode<Width>& node = bvh.node(ref);
      F entry;
      const unsigned mask =
          intersect_children<Width, kNonNegativeEntry, kOctant>(node, box_ray, cull_tmin, splat<F>(cull_tmax), entry);
      prefetch_children<Width, kLeaves>(bvh, node, mask);
      if (mask != 0) {
        const int first = __builtin_ctz(mask);
        const unsigned rest = mask & (mask - 1);
        if (rest == 0) {
          ref = node.child[first];
          continue;
        }
        if ((rest & (rest - 1)) == 0) {  // two: push the farther, descend into the nearer
          const int second = __builtin_ctz(rest);
          const float first_entry = entry[first], second_entry = entry[second];
          const bool second_nearer = second_entry < first_entry;
          const std::uint32_t near_ref = second_nearer ? node.child[second] : node.child[first];
          const std::uint32_t far_ref = second_nearer ? node.child[first] : node.child[second];
          stack[stack_size].ref = far_ref;
          stack[stack_size].entry = second_nearer ? first_entry : second_entry;
          ++stack_size;
          ref = near_ref;
          continue;
        }
        // More: push all but the nearest, farthest first.
        PendingChild hits[Width];
        const int count = sort_by_entry<Width>(node, mask, entry, hits);
        for (int i = 0; i < count - 1; ++i) {
          stack[stack_size + i].ref = hits[i].ref;
          stack[stack_size + i].entry = hits[i].entry;
        }
        stack_size += count - 1;
        ref = hits[count - 1].ref;
        continue;
      }
    } else {
      const std::uint32_t first_pack = ChildRef::first_pack(ref), packs = ChildRef::pack_count(ref);
      bool found = false;
      TrianglePack gathered;
      for (std::uint32_t p = 0; p < packs; ++p) {
        counters.test_triangles(kPackWidth);
        found |= leaf_tester.closest(leaf_pack<Width, kLeaves>(bvh, first_pack, p, gathered), ray.tmin, tmax, hit, filter,
                                     traced.t_scale);
      }
      if (found) cull_tmax = widen_upper(tmax);
    }
    for (;;) {
      if (stack_size == 0) {
        hit.t = traced.to_caller_t(hit.t);
        return hit;
      }
      const PendingChild pending = stack[--stack_size];
      if (pending.entry <= cull_tmax) {
        ref = pending.ref;
        break;
      }
    }
  }
}

// Any hit: the first triangle found ends the walk, so children are taken in
// slot order, unsorted (nearest-first measured the same on shadow rays, and
// costs a sort per node).
template <int Width, WideLeaves kLeaves, class Test, bool kNonNegativeEntry, int kOctant, class Filter = AcceptEveryHit>
bool walk_any(const WideBvh<Width>& bvh, const Ray& input, const Filter& filter = {}) {
  using F = typename Lanes<Width>::F;
  const TraceableRay traced(input);
  const Ray& ray = traced.ray;
  if (bvh.empty() || is_degenerate_ray(ray)) return false;
  const BoxRay<Width> box_ray(ray);
  const LeafTester<Test> leaf_tester(ray);
  const F cull_tmin = splat<F>(widen_lower(ray.tmin));
  const F cull_tmax = splat<F>(widen_upper(ray.tmax));

  std::uint32_t stack[kWideStackLevels * (Width - 1) + 1];
  int stack_size = 0;
  std::uint32_t ref = 0;
  for (;;) {
    if (!ChildRef::is_leaf(ref)) {
      const WideNode<Width>& node = bvh.node(ref);
      F entry;
      const unsigned mask = intersect_children<Width, kNonNegativeEntry, kOctant>(node, box_ray, cull_tmin,
                                                                                     cull_tmax, entry);
      prefetch_children<Width, kLeaves>(bvh, node, mask);
      if (mask != 0) {
        if ((mask & (mask - 1)) == 0) {
          ref = node.child[__builtin_ctz(mask)];
          continue;
        }
        (void)entry;  // no order, and the interval never shrinks
        unsigned rest = mask;
        ref = node.child[__builtin_ctz(rest)];
        for (rest &= rest - 1; rest != 0; rest &= rest - 1) stack[stack_size++] = node.child[__builtin_ctz(rest)];
        continue;
      }
    } else {
      const std::uint32_t first_pack = ChildRef::first_pack(ref), packs = ChildRef::pack_count(ref);
      TrianglePack gathered;
      for (std::uint32_t p = 0; p < packs; ++p)
        if (leaf_tester.any(leaf_pack<Width, kLeaves>(bvh, first_pack, p, gathered), ray.tmin, ray.tmax, filter, traced.t_scale))
          return true;
    }
    if (stack_size == 0) return false;
    ref = stack[--stack_size];
  }
}

// The walk is specialized on the ray's octant (see SlabRows) for the
// common rays, tmin >= 0; TraceableRay keeps the sign of tmin and of every
// direction component (it scales by a power of two and clamps), so the
// input's signs pick the walk. A NaN tmin takes the general walk, which
// rejects the ray.
inline int ray_octant(const Ray& ray) { return direction_octant(ray.dir); }

template <int Width, WideLeaves kLeaves, class Test, class Counters, class Filter = AcceptEveryHit>
Hit trace_closest(const WideBvh<Width>& bvh, const Ray& ray, Counters& counters, const Filter& filter = {}) {
  if (!(ray.tmin >= 0.0f)) return walk_closest<Width, kLeaves, Test, false, -1>(bvh, ray, counters, filter);
  switch (ray_octant(ray)) {
    case 0: return walk_closest<Width, kLeaves, Test, true, 0>(bvh, ray, counters, filter);
    case 1: return walk_closest<Width, kLeaves, Test, true, 1>(bvh, ray, counters, filter);
    case 2: return walk_closest<Width, kLeaves, Test, true, 2>(bvh, ray, counters, filter);
    case 3: return walk_closest<Width, kLeaves, Test, true, 3>(bvh, ray, counters, filter);
    case 4: return walk_closest<Width, kLeaves, Test, true, 4>(bvh, ray, counters, filter);
    case 5: return walk_closest<Width, kLeaves, Test, true, 5>(bvh, ray, counters, filter);
    case 6: return walk_closest<Width, kLeaves, Test, true, 6>(bvh, ray, counters, filter);
    default: return walk_closest<Width, kLeaves, Test, true, 7>(bvh, ray, counters, filter);
  }
}
template <int Width, WideLeaves kLeaves, class Test, class Filter = AcceptEveryHit>
bool trace_any(const WideBvh<Width>& bvh, const Ray& ray, const Filter& filter = {}) {
  if (!(ray.tmin >= 0.0f)) return walk_any<Width, kLeaves, Test, false, -1>(bvh, ray, filter);
  switch (ray_octant(ray)) {
    case 0: return walk_any<Width, kLeaves, Test, true, 0>(bvh, ray, filter);
    case 1: return walk_any<Width, kLeaves, Test, true, 1>(bvh, ray, filter);
    case 2: return walk_any<Width, kLeaves, Test, true, 2>(bvh, ray, filter);
    case 3: return walk_any<Width, kLeaves, Test, true, 3>(bvh, ray, filter);
    case 4: return walk_any<Width, kLeaves, Test, true, 4>(bvh, ray, filter);
    case 5: return walk_any<Width, kLeaves, Test, true, 5>(bvh, ray, filter);
    case 6: return walk_any<Width, kLeaves, Test, true, 6>(bvh, ray, filter);
    default: return walk_any<Width, kLeaves, Test, true, 7>(bvh, ray, filter);
  }
}

// The batch entry points each instruction set exports (wide_kernels.hpp).
template <int Width, WideLeaves kLeaves>
void intersect_rays(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays, Hit* hits, std::size_t count) {
  NoTraversalCounters counters;
  if (test == TriangleTest::moller_trumbore) {
    for (std::size_t i = 0; i < count; ++i) hits[i] = trace_closest<Width, kLeaves, MollerTrumboreTest>(bvh, rays[i], counters);
  } else {
    for (std::size_t i = 0; i < count; ++i) hits[i] = trace_closest<Width, kLeaves, WatertightTest>(bvh, rays[i], counters);
  }
}

template <int Width, WideLeaves kLeaves>
void intersect_rays_counting(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays, Hit* hits,
                             RayCost* costs, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    TraversalCounters counters;
    hits[i] = test == TriangleTest::moller_trumbore
                  ? trace_closest<Width, kLeaves, MollerTrumboreTest>(bvh, rays[i], counters)
                  : trace_closest<Width, kLeaves, WatertightTest>(bvh, rays[i], counters);
    costs[i] = {static_cast<std::uint32_t>(counters.nodes_visited),
                static_cast<std::uint32_t>(counters.triangles_tested)};
  }
}

template <int Width, WideLeaves kLeaves>
void occluded_rays(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays, std::uint8_t* occluded,
                   std::size_t count) {
  if (test == TriangleTest::moller_trumbore) {
    for (std::size_t i = 0; i < count; ++i) occluded[i] = trace_any<Width, kLeaves, MollerTrumboreTest>(bvh, rays[i]);
  } else {
    for (std::size_t i = 0; i < count; ++i) occluded[i] = trace_any<Width, kLeaves, WatertightTest>(bvh, rays[i]);
  }
}

#include "wide_stream_kernel.hpp"

// Filtered queries (rtaccel/hit_filter.hpp): the watertight test (the
// default) walks specialized by octant as the unfiltered queries do;
// Moller-Trumbore takes the general walk, which keeps the kernels' code small.
template <int Width, WideLeaves kLeaves>
void intersect_rays_filtered(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays, Hit* hits,
                             std::size_t count, const HitFilter& filter) {
  NoTraversalCounters counters;
  for (std::size_t i = 0; i < count; ++i) {
    const FilterCandidates candidates(filter, rays[i]);
    hits[i] = test == TriangleTest::moller_trumbore
                  ? walk_closest<Width, kLeaves, MollerTrumboreTest, false, -1>(bvh, rays[i], counters, candidates)
                  : trace_closest<Width, kLeaves, WatertightTest>(bvh, rays[i], counters, candidates);
  }
}

template <int Width, WideLeaves kLeaves>
void occluded_rays_filtered(const WideBvh<Width>& bvh, TriangleTest test, const Ray* rays, std::uint8_t* occluded,
                            std::size_t count, const HitFilter& filter) {
  for (std::size_t i = 0; i < count; ++i) {
    const FilterCandidates candidates(filter, rays[i]);
    occluded[i] = test == TriangleTest::moller_trumbore
                      ? walk_any<Width, kLeaves, MollerTrumboreTest, false, -1>(bvh, rays[i], candidates)
                      : trace_any<Width, kLeaves, WatertightTest>(bvh, rays[i], candidates);
  }
}
