// Scene queries: the walk of scene_trace.hpp per ray, or one batch through a
// single mesh's structure where the scene is just that mesh.
#include <optional>

#include "../batch.hpp"
#include "rtaccel/scene.hpp"
#include "scene_state.hpp"
#include "scene_trace.hpp"

namespace rtaccel {

namespace {

const Scene::Committed& committed_or_throw(const std::shared_ptr<const Scene::Committed>& committed) {
  if (!committed) throw SceneError("scene query: the scene has never been committed");
  return *committed;
}

void check_masks(std::size_t rays, std::span<const std::uint32_t> masks) {
  if (!masks.empty() && masks.size() != rays)
    throw std::invalid_argument("scene query: " + std::to_string(rays) + " rays but " + std::to_string(masks.size()) +
                                " masks");
}


// A scene whose only entry is one mesh, placed directly or through one
// instance of a one-mesh scene, traces a batch through that mesh's structure
// as one batch: the top level would add only a box test and a virtual call
// per ray. The answers are the general walk's: the same traceable ray, the
// same transform, the same structure.
struct DirectPath {
  const Accelerator* mesh = nullptr;
  GeometryId geom = 0;
  std::uint32_t instance_id = kInvalidId;
  const Scene::Committed::Entry* instance = nullptr;  // null: the mesh is placed directly
};

std::optional<DirectPath> direct_path(const Scene::Committed& scene, std::span<const std::uint32_t> masks) {
  if (!masks.empty() || scene.entries.size() != 1) return std::nullopt;
  const Scene::Committed::Entry& entry = scene.entries[0];
  if (entry.mask == 0) return std::nullopt;
  if (entry.kind == EntryKind::mesh) return DirectPath{entry.mesh.get(), entry.geom, kInvalidId, nullptr};
  if (entry.kind != EntryKind::instance || entry.child->entries.size() != 1) return std::nullopt;
  const Scene::Committed::Entry& inner = entry.child->entries[0];
  if (inner.kind != EntryKind::mesh || inner.mask == 0) return std::nullopt;
  return DirectPath{inner.mesh.get(), inner.geom, entry.instance_id, &entry};
}

// Rays per chunk of a transformed direct batch: the structure's own batch
// runs a chunk this size on the calling thread.
constexpr std::size_t kDirectChunk = detail::kRaysPerTask;

template <class Result, class TraceChunk, class Finish>
void trace_direct(const DirectPath& path, unsigned threads, std::span<const Ray> rays, std::span<Result> results,
                  TraceChunk&& trace_chunk, Finish&& finish) {
  if (path.instance == nullptr || !path.instance->transformed) {
    trace_chunk(rays, results);
    for (std::size_t i = 0; i < rays.size(); ++i) finish(results[i], 1.0f);
    return;
  }
  detail::for_each_ray_parallel(threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t first = begin; first < end; first += kDirectChunk) {
      const std::size_t count = std::min(kDirectChunk, end - first);
      Ray local[kDirectChunk];
      float t_scale[kDirectChunk];
      for (std::size_t i = 0; i < count; ++i) {
        const TraceableRay traced(rays[first + i]);
        local[i] = scene_trace::to_object_space(*path.instance, traced.ray, traced.ray.tmax);
        t_scale[i] = traced.t_scale;
        if (is_degenerate_ray(traced.ray)) local[i].tmin = INFINITY;  // misses, as the general walk
      }
      trace_chunk(std::span<const Ray>(local, count), results.subspan(first, count));
      for (std::size_t i = 0; i < count; ++i) finish(results[first + i], t_scale[i]);
    }
  });
}

}  // namespace

Hit Scene::intersect(const Ray& ray, std::uint32_t mask) const {
  return scene_trace::intersect(committed_or_throw(state_->committed), ray, mask);
}

bool Scene::occluded(const Ray& ray, std::uint32_t mask) const {
  return scene_trace::occluded(committed_or_throw(state_->committed), ray, mask);
}

Hit Scene::intersect(const Ray& ray, std::uint32_t mask, const SceneFilter& filter) const {
  if (filter.filter.accept == nullptr) throw std::invalid_argument("scene query: a SceneFilter without a function");
  return scene_trace::intersect(committed_or_throw(state_->committed), ray, mask, &filter);
}

bool Scene::occluded(const Ray& ray, std::uint32_t mask, const SceneFilter& filter) const {
  if (filter.filter.accept == nullptr) throw std::invalid_argument("scene query: a SceneFilter without a function");
  return scene_trace::occluded(committed_or_throw(state_->committed), ray, mask, &filter);
}

void Scene::intersect(std::span<const Ray> rays, std::span<Hit> hits, std::span<const std::uint32_t> masks) const {
  const Committed& scene = committed_or_throw(state_->committed);
  detail::check_batch_sizes(rays.size(), hits.size());
  check_masks(rays.size(), masks);
  if (const std::optional<DirectPath> path = direct_path(scene, masks)) {
    trace_direct(
        *path, state_->options.build.threads, rays, hits,
        [&](std::span<const Ray> chunk, std::span<Hit> out) { path->mesh->intersect(chunk, out); },
        [&](Hit& hit, float t_scale) {
          if (!hit.is_hit()) return;
          hit.t *= t_scale;
          hit.geom = path->geom;
          hit.inst = path->instance_id;
        });
    return;
  }
  detail::for_each_ray_parallel(state_->options.build.threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      hits[i] = scene_trace::intersect(scene, rays[i], masks.empty() ? 0xFFFFFFFFu : masks[i]);
  });
}

void Scene::occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded,
                     std::span<const std::uint32_t> masks) const {
  const Committed& scene = committed_or_throw(state_->committed);
  detail::check_batch_sizes(rays.size(), occluded.size());
  check_masks(rays.size(), masks);
  if (const std::optional<DirectPath> path = direct_path(scene, masks)) {
    trace_direct(
        *path, state_->options.build.threads, rays, occluded,
        [&](std::span<const Ray> chunk, std::span<std::uint8_t> out) { path->mesh->occluded(chunk, out); },
        [](std::uint8_t&, float) {});
    return;
  }
  detail::for_each_ray_parallel(state_->options.build.threads, rays.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      occluded[i] = scene_trace::occluded(scene, rays[i], masks.empty() ? 0xFFFFFFFFu : masks[i]) ? 1 : 0;
  });
}

}  // namespace rtaccel
