// Hit filters: a caller's test of each candidate hit during traversal, as
// Embree's intersection and occlusion filter functions (alpha-tested leaves,
// a ray that ignores the surface it starts on, collecting several hits).
//
// A structure runs the filter on a candidate only after its own tests accept
// it: within the ray's current interval and, for closest hit, preferred over
// the best hit so far. A rejected candidate is as if the triangle were not
// there; an accepted one becomes the best hit (closest) or ends the query
// (any hit). Candidates arrive in traversal order, not by distance, and the
// same triangle may be offered more than once (a wide leaf's exact path).
//
// The structures' inline queries take the filter as a template parameter:
// AcceptEveryHit, the default, compiles to nothing, so unfiltered queries
// pay nothing for the hook.
#pragma once

#include <cstdint>

#include "rtaccel/geometry.hpp"

namespace rtaccel {

// A filter through the runtime interface: accept(context, ray, candidate)
// with the ray as the caller passed it and the candidate's t in its units
// (candidate.geom and .inst are kInvalidId, except where a Scene fills them).
// Called concurrently from the querying threads.
struct HitFilter {
  bool (*accept)(const void* context, const Ray& ray, const Hit& candidate) = nullptr;
  const void* context = nullptr;
};

// The inline queries' default: every candidate is accepted, and the check
// compiles out.
struct AcceptEveryHit {
  static constexpr bool kActive = false;
  bool operator()(const Hit&) const { return true; }
};

// A HitFilter bound to the caller's ray, for the inline queries.
class FilterCandidates {
 public:
  static constexpr bool kActive = true;
  FilterCandidates(const HitFilter& filter, const Ray& caller_ray) : filter_(filter), ray_(caller_ray) {}
  bool operator()(const Hit& candidate) const { return filter_.accept(filter_.context, ray_, candidate); }

 private:
  HitFilter filter_;
  const Ray& ray_;
};

// The structures' one call site: the candidate in the caller's units (the
// traced ray's t times TraceableRay::t_scale), filtered when the filter is active.
template <class Filter>
[[gnu::always_inline]] inline bool filter_accepts(const Filter& filter, float traced_t, float t_scale,
                                                  std::uint32_t prim, float u, float v) {
  if constexpr (Filter::kActive) {
    return filter(Hit{traced_t * t_scale, prim, u, v});
  } else {
    (void)filter, (void)traced_t, (void)t_scale, (void)prim, (void)u, (void)v;
    return true;
  }
}

}  // namespace rtaccel
