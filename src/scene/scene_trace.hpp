// One ray through a committed scene: the top level's BVH2 walk with a leaf
// callback per entry kind. A mesh entry asks its structure (one virtual call
// per entry a ray reaches); an instance entry moves the ray into the
// instanced scene's space, where t is unchanged (the direction is
// transformed, not renormalized), and walks that scene; a user entry walks
// the BVH2 over its primitives and calls back.
#pragma once

#include <tuple>

#include "committed_scene.hpp"
#include "rtaccel/bvh/traverse.hpp"

namespace rtaccel::scene_trace {

// The answer among hits at the same distance: the lowest (inst, geom, prim),
// as a single mesh prefers the lowest triangle index.
inline bool is_preferred(const Hit& candidate, const Hit& best) {
  if (candidate.t != best.t) return candidate.t < best.t;
  return std::tie(candidate.inst, candidate.geom, candidate.prim) < std::tie(best.inst, best.geom, best.prim);
}

// The SceneFilter of one query, if any, and the query's TraceableRay scale:
// the walk runs on the traceable ray, the filter speaks the caller's units.
struct QueryFilter {
  const SceneFilter* filter = nullptr;
  float t_scale = 1.0f;
};

// What a mesh structure's HitFilter carries: the query's filter and the ids
// the structure does not know.
struct MeshCandidates {
  const QueryFilter* query;
  GeometryId geom;
  std::uint32_t instance_id;

  static bool accept(const void* context, const Ray& ray, const Hit& candidate) {
    const MeshCandidates& self = *static_cast<const MeshCandidates*>(context);
    const float scale = self.query->t_scale;  // a power of two: the rescaling is exact
    Ray caller = ray;
    Hit hit = candidate;
    if (scale != 1.0f) {
      caller.dir = ray.dir / scale;
      caller.tmin = ray.tmin * scale;
      caller.tmax = ray.tmax * scale;
      hit.t = candidate.t * scale;
    }
    hit.geom = self.geom;
    hit.inst = self.instance_id;
    const HitFilter& filter = self.query->filter->filter;
    return filter.accept(filter.context, caller, hit);
  }
};

template <bvh::Query kQuery>
bool filters_entry(const QueryFilter* query, const Scene::Committed::Entry& entry) {
  const bool marked = kQuery == bvh::Query::closest ? entry.filtered_closest : entry.filtered_any;
  return query != nullptr && (marked || query->filter->every_mesh);
}

inline Ray to_object_space(const Scene::Committed::Entry& entry, const Ray& ray, float tmax) {
  Ray local = ray;
  if (entry.transformed) {
    local.org = entry.world_to_object.point(ray.org);
    local.dir = entry.world_to_object.vector(ray.dir);
  }
  local.tmax = tmax;
  return local;
}

// Closest hit: lowers best (and tmax) to any preferred hit; returns whether it found one.
// Any hit: returns true at the first hit.
template <bvh::Query kQuery>
bool trace(const Scene::Committed& scene, const Ray& ray, std::uint32_t mask, std::uint32_t instance_id, Hit& best,
           const QueryFilter* filter);

template <bvh::Query kQuery>
bool trace_user(const UserLevel& level, const Ray& ray, GeometryId geom, std::uint32_t instance_id, Hit& best) {
  const UserGeometry& user = *level.geometry;
  return bvh::traverse<kQuery>(level.nodes, ray, [&](std::uint32_t first, std::uint32_t count, float& tmax) {
    bool found = false;
    for (std::uint32_t i = first; i < first + count; ++i) {
      const std::uint32_t primitive = level.leaf_order[i];
      Ray clipped = ray;
      clipped.tmax = tmax;
      if constexpr (kQuery == bvh::Query::any) {
        Hit ignored;
        if (user.occluded ? user.occluded(clipped, primitive) : user.intersect(clipped, primitive, ignored))
          return true;
      } else {
        Hit candidate;
        candidate.geom = geom;
        candidate.inst = instance_id;
        if (!user.intersect(clipped, primitive, candidate)) continue;
        // A callback's answer outside the interval, or NaN, is no hit.
        if (!(candidate.t >= ray.tmin && candidate.t <= tmax)) continue;
        candidate.prim = primitive;
        candidate.geom = geom;
        candidate.inst = instance_id;
        if (!is_preferred(candidate, best)) continue;
        best = candidate;
        tmax = candidate.t;
        found = true;
      }
    }
    return found;
  });
}

template <bvh::Query kQuery>
bool trace_entry(const Scene::Committed::Entry& entry, const Ray& ray, float tmax, std::uint32_t mask,
                 std::uint32_t instance_id, Hit& best, const QueryFilter* filter) {
  if ((entry.mask & mask) == 0) return false;
  switch (entry.kind) {
    case EntryKind::mesh: {
      Ray clipped = ray;
      clipped.tmax = tmax;
      const bool filtered = filters_entry<kQuery>(filter, entry);
      const MeshCandidates candidates{filter, entry.geom, instance_id};
      const HitFilter mesh_filter{&MeshCandidates::accept, &candidates};
      if constexpr (kQuery == bvh::Query::any) {
        std::uint8_t blocked = 0;
        if (filtered)
          entry.mesh->occluded_filtered({&clipped, 1}, {&blocked, 1}, mesh_filter);
        else
          entry.mesh->occluded({&clipped, 1}, {&blocked, 1});
        return blocked != 0;
      } else {
        Hit candidate;
        if (filtered)
          entry.mesh->intersect_filtered({&clipped, 1}, {&candidate, 1}, mesh_filter);
        else
          entry.mesh->intersect({&clipped, 1}, {&candidate, 1});
        if (!candidate.is_hit()) return false;
        candidate.geom = entry.geom;
        candidate.inst = instance_id;
        if (!is_preferred(candidate, best)) return false;
        best = candidate;
        return true;
      }
    }
    case EntryKind::user: {
      Ray clipped = ray;
      clipped.tmax = tmax;
      return trace_user<kQuery>(*entry.user, clipped, entry.geom, instance_id, best);
    }
    case EntryKind::instance: {
      const Ray local = to_object_space(entry, ray, tmax);
      if (is_degenerate_ray(local)) return false;
      return trace<kQuery>(*entry.child, local, mask, entry.instance_id, best, filter);
    }
  }
  return false;
}

template <bvh::Query kQuery>
bool trace(const Scene::Committed& scene, const Ray& ray, std::uint32_t mask, std::uint32_t instance_id, Hit& best,
           const QueryFilter* filter) {
  Ray clipped = ray;
  clipped.tmax = std::min(ray.tmax, best.t);
  const auto trace_leaf = [&](std::uint32_t first, std::uint32_t count, float& tmax) {
    bool found = false;
    for (std::uint32_t i = first; i < first + count; ++i) {
      if (!trace_entry<kQuery>(scene.entries[i], ray, tmax, mask, instance_id, best, filter)) continue;
      if constexpr (kQuery == bvh::Query::any) return true;
      tmax = best.t;
      found = true;
    }
    return found;
  };
  // A top level that is one leaf (a scene of one entry, the common
  // instanced object) only culls what the entry's own walk culls anyway.
  if (scene.top_level.size() == 1) {
    float tmax = clipped.tmax;
    return trace_leaf(scene.top_level[0].first_index, scene.top_level[0].triangle_count, tmax);
  }
  return bvh::traverse<kQuery>(scene.top_level, clipped, trace_leaf);
}

// The whole query: the ray made traceable once (rtaccel::TraceableRay), so
// that the top level's box tests see what the structures see.
inline Hit intersect(const Scene::Committed& scene, const Ray& input, std::uint32_t mask,
                     const SceneFilter* filter = nullptr) {
  const TraceableRay traced(input);
  Hit best;
  if (is_degenerate_ray(traced.ray)) return best;
  best.t = std::numeric_limits<float>::infinity();
  const QueryFilter query{filter, traced.t_scale};
  if (!trace<bvh::Query::closest>(scene, traced.ray, mask, kInvalidId, best, filter ? &query : nullptr)) return Hit{};
  best.t = traced.to_caller_t(best.t);
  return best;
}

inline bool occluded(const Scene::Committed& scene, const Ray& input, std::uint32_t mask,
                     const SceneFilter* filter = nullptr) {
  const TraceableRay traced(input);
  if (is_degenerate_ray(traced.ray)) return false;
  Hit best;
  const QueryFilter query{filter, traced.t_scale};
  return trace<bvh::Query::any>(scene, traced.ray, mask, kInvalidId, best, filter ? &query : nullptr);
}

}  // namespace rtaccel::scene_trace
