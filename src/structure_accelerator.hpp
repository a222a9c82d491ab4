// One Accelerator implementation for every structure. A structure is plain
// data; a tracer adapts it to three range calls (closest hit, any hit, closest
// hit with counts over rays[0, count)) and, where the structure allows it, to
// refitting. This adapter adds the batch loops, the thread count and the
// statistics, once for all of them.
#pragma once

#include <utility>

#include "batch.hpp"
#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/refit.hpp"

namespace rtaccel::detail {

// A tracer has:
//   void intersect(TriangleTest, const Ray*, Hit*, std::size_t) const;
//   void occluded(TriangleTest, const Ray*, std::uint8_t*, std::size_t) const;
//   void intersect_counting(TriangleTest, const Ray*, Hit*, RayCost*, std::size_t) const;
//   void intersect_filtered(TriangleTest, const Ray*, Hit*, std::size_t, const HitFilter&) const;
//   void occluded_filtered(TriangleTest, const Ray*, std::uint8_t*, std::size_t, const HitFilter&) const;
// optionally whole-batch calls, which then answer intersect() and occluded()
// (a tracer that reorders its rays needs the whole batch, not ranges),
//   void intersect_batch(TriangleTest, unsigned threads, std::span<const Ray>, std::span<Hit>) const;
//   void occluded_batch(TriangleTest, unsigned threads, std::span<const Ray>, std::span<std::uint8_t>) const;
// and, if the structure can be refitted,
//   bool can_refit() const;
//   template <class Visit> void for_each_triangle_id(Visit&&) const;
//   void refit(const TriangleMesh&, unsigned threads);
//   double sah_cost(float traversal_cost, float triangle_cost) const;
// and, if it can be saved (rtaccel/saved_structure.hpp),
//   std::vector<std::byte> save(std::size_t mesh_triangles) const;
template <class Tracer>
class StructureAccelerator final : public Accelerator {
 public:
  StructureAccelerator(Tracer tracer, const BuildOptions& options, AccelStats stats)
      : tracer_(std::move(tracer)), threads_(options.threads), test_(options.triangle_test), stats_(std::move(stats)) {
    stats_.triangle_test = to_string(test_);
    stats_.sah_cost_at_build = stats_.sah_cost;
  }

  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const override {
    check_batch_sizes(rays.size(), hits.size());
    if constexpr (kTracesBatches) {
      tracer_.intersect_batch(test_, threads_, rays, hits);
    } else {
      for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
        tracer_.intersect(test_, rays.data() + begin, hits.data() + begin, end - begin);
      });
    }
  }
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override {
    check_batch_sizes(rays.size(), occluded.size());
    if constexpr (kTracesBatches) {
      tracer_.occluded_batch(test_, threads_, rays, occluded);
    } else {
      for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
        tracer_.occluded(test_, rays.data() + begin, occluded.data() + begin, end - begin);
      });
    }
  }
  void intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const override {
    check_batch_sizes(rays.size(), hits.size());
    check_batch_sizes(rays.size(), costs.size());
    for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      tracer_.intersect_counting(test_, rays.data() + begin, hits.data() + begin, costs.data() + begin, end - begin);
    });
  }
  void intersect_filtered(std::span<const Ray> rays, std::span<Hit> hits, const HitFilter& filter) const override {
    check_batch_sizes(rays.size(), hits.size());
    for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      tracer_.intersect_filtered(test_, rays.data() + begin, hits.data() + begin, end - begin, filter);
    });
  }
  void occluded_filtered(std::span<const Ray> rays, std::span<std::uint8_t> occluded,
                         const HitFilter& filter) const override {
    check_batch_sizes(rays.size(), occluded.size());
    for_each_ray_parallel(threads_, rays.size(), [&](std::size_t begin, std::size_t end) {
      tracer_.occluded_filtered(test_, rays.data() + begin, occluded.data() + begin, end - begin, filter);
    });
  }
  AccelStats stats() const override { return stats_; }

  bool can_refit() const override {
    if constexpr (kRefittable) {
      return tracer_.can_refit();
    } else {
      return false;
    }
  }
  bool refit(const TriangleMesh& mesh) override {
    if constexpr (kRefittable) {
      if (!tracer_.can_refit()) return false;
      const bool same = bvh::holds_same_valid_triangles(
          mesh, stats_.triangles, stats_.valid_triangles,
          [&](auto&& visit) { tracer_.for_each_triangle_id(visit); });
      if (!same) return false;
      tracer_.refit(mesh, threads_);
      stats_.sah_cost = tracer_.sah_cost(stats_.sah_traversal_cost, stats_.sah_triangle_cost);
      ++stats_.refits;
      return true;
    } else {
      (void)mesh;
      return false;
    }
  }
  std::vector<std::byte> save() const override {
    if constexpr (requires { tracer_.save(std::size_t{}); }) {
      return tracer_.save(stats_.triangles);
    } else {
      return Accelerator::save();
    }
  }

 private:
  static constexpr bool kRefittable = requires(Tracer& tracer, const TriangleMesh& mesh) {
    tracer.refit(mesh, 1u);
  };
  static constexpr bool kTracesBatches = requires(const Tracer& tracer, std::span<const Ray> rays,
                                                  std::span<Hit> hits, std::span<std::uint8_t> occluded) {
    tracer.intersect_batch(TriangleTest::watertight, 1u, rays, hits);
    tracer.occluded_batch(TriangleTest::watertight, 1u, rays, occluded);
  };

  Tracer tracer_;
  unsigned threads_;
  TriangleTest test_;
  AccelStats stats_;
};

// The tracer of a structure with inline single-ray queries
// (intersect<Test>(ray[, counters]) -> Hit, occluded<Test>(ray) -> bool).
template <class Structure>
struct InlineTracer {
  Structure structure;

  void intersect(TriangleTest test, const Ray* rays, Hit* hits, std::size_t count) const {
    with_triangle_test(test, [&]<class Test>() {
      for (std::size_t i = 0; i < count; ++i) hits[i] = structure.template intersect<Test>(rays[i]);
    });
  }
  void occluded(TriangleTest test, const Ray* rays, std::uint8_t* occluded, std::size_t count) const {
    with_triangle_test(test, [&]<class Test>() {
      for (std::size_t i = 0; i < count; ++i) occluded[i] = structure.template occluded<Test>(rays[i]) ? 1 : 0;
    });
  }
  void intersect_counting(TriangleTest test, const Ray* rays, Hit* hits, RayCost* costs, std::size_t count) const {
    with_triangle_test(test, [&]<class Test>() {
      for (std::size_t i = 0; i < count; ++i) {
        bvh::TraversalCounters counters;
        hits[i] = structure.template intersect<Test>(rays[i], counters);
        costs[i] = {static_cast<std::uint32_t>(counters.nodes_visited),
                    static_cast<std::uint32_t>(counters.triangles_tested)};
      }
    });
  }
  void intersect_filtered(TriangleTest test, const Ray* rays, Hit* hits, std::size_t count,
                          const HitFilter& filter) const {
    with_triangle_test(test, [&]<class Test>() {
      for (std::size_t i = 0; i < count; ++i)
        hits[i] = structure.template intersect<Test>(rays[i], bvh::NoTraversalCounters{},
                                                     FilterCandidates(filter, rays[i]));
    });
  }
  void occluded_filtered(TriangleTest test, const Ray* rays, std::uint8_t* occluded, std::size_t count,
                         const HitFilter& filter) const {
    with_triangle_test(test, [&]<class Test>() {
      for (std::size_t i = 0; i < count; ++i)
        occluded[i] = structure.template occluded<Test>(rays[i], bvh::NoTraversalCounters{},
                                                        FilterCandidates(filter, rays[i]))
                          ? 1
                          : 0;
    });
  }
};

}  // namespace rtaccel::detail
