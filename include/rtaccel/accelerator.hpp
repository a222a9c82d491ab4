// The one runtime interface over every acceleration structure.
//
// The virtual functions are crossed once per batch of rays; inside, each
// structure runs its own inline traversal. Batch queries are split across a
// oneTBB thread pool of `BuildOptions::threads` threads; every ray is traced
// independently, so the results do not depend on the thread count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtaccel/geometry.hpp"
#include "rtaccel/hit_filter.hpp"
#include "rtaccel/mesh.hpp"

namespace rtaccel {

struct BuildOptions {
  std::string accel = "bvh8";  // see accelerator_names(); the fastest tracer by default
  unsigned threads = 0;           // 0: all hardware threads
  // Every structure runs either test; watertight is the default because a ray
  // through a shared edge must not leak, and its cost is within noise (see
  // "What the triangle test costs" in docs/bench.md).
  TriangleTest triangle_test = TriangleTest::watertight;

  // BVH builders.
  unsigned max_leaf_size = 4;       // bvh-median: a node with more triangles is split
  unsigned sah_max_leaf_size = 8;   // bvh-sah: a leaf never holds more (except at max_depth)
  unsigned max_depth = 64;          // a node at this depth becomes a leaf (1..64)
  unsigned sah_bins = 16;      // binned SAH: bins per axis (Wald 2007 uses 16-32; 2..64 allowed)
  // SAH cost model (Goldsmith and Salmon 1987; MacDonald and Booth 1990):
  // cost(node) = traversal_cost + sum over children of area(child)/area(node) * cost(child),
  // cost(leaf) = triangle_cost * triangles.
  float sah_traversal_cost = 1.0f;
  float sah_triangle_cost = 1.0f;
  // Spatial splits (bvh-sbvh, Stich, Friedrich and Dietrich 2009): at most
  // this fraction of extra triangle references (0.25: 25% more references
  // than triangles); 0 turns spatial splits off.
  float spatial_split_budget = 0.25f;

  // Wide BVHs (bvh4, bvh8): which SIMD kernel traces them. "auto" takes the
  // widest the CPU has: "avx512" (F, DQ, VL, BW), else "avx2", else
  // "portable" (SSE2 on x86-64, plain code elsewhere); naming a kernel the
  // CPU lacks is an error.
  std::string wide_isa = "auto";
  // Wide BVHs: the binary tree they collapse. "sah": binned SAH with leaves
  // costed in whole packs (the default); "morton": a linear BVH
  // (bvh/morton_builder.hpp), for structures rebuilt every frame.
  std::string wide_builder = "sah";

  // Uniform grid: about grid_lambda * triangles cells (Cleary and Wyvill 1988),
  // never more than grid_max_cells. A sweep of lambda = 0.5..16 on bunny00,
  // uniform:100000 and clustered:100000 (primary and diffuse rays, one
  // thread) showed a flat optimum between 2 and 8, falling off outside it;
  // 4 sits in the middle of that plateau.
  float grid_lambda = 4.0f;
  std::size_t grid_max_cells = std::size_t{1} << 24;
};

struct AccelStats {
  std::string accel;
  std::size_t triangles = 0;        // triangles in the mesh
  std::size_t valid_triangles = 0;  // triangles the structure holds
  std::size_t nodes = 0;            // all nodes, leaves included
  std::size_t leaves = 0;
  unsigned max_depth = 0;  // root has depth 0
  double mean_leaf_triangles = 0;
  std::size_t max_leaf_triangles = 0;
  std::size_t node_bytes = 0;
  std::size_t index_bytes = 0;     // maps from leaf order back to mesh triangle index (wide BVHs: and their node list)
  std::size_t triangle_bytes = 0;  // precomputed triangle data for the intersection test
  // Compact structures read the mesh's vertices: this is their own copy of
  // its positions and indices (make_accelerator copies; 0 when they share
  // the caller's mesh, see make_compact_accelerator).
  std::size_t mesh_copy_bytes = 0;
  std::size_t total_bytes() const { return node_bytes + index_bytes + triangle_bytes + mesh_copy_bytes; }
  double bytes_per_triangle() const {
    return valid_triangles == 0 ? 0.0 : double(total_bytes()) / double(valid_triangles);
  }
  std::size_t bytes_per_node = 0;
  double sah_cost = 0;  // with the cost constants below; 0 where not meaningful
  // sah_cost right after the build; sah_cost moves away from it with each
  // refit (the rebuild policy of Scene compares the two).
  double sah_cost_at_build = 0;
  std::size_t refits = 0;  // refits since the build
  float sah_traversal_cost = 0;
  float sah_triangle_cost = 0;
  double build_ms = 0;
  std::string triangle_test;  // "watertight" or "moller-trumbore"
  std::string simd;           // wide BVHs: the kernel tracing them ("avx2", "portable"); else empty

  // Uniform grid only (nodes counts its cells, leaves its non-empty cells).
  std::array<int, 3> cells_per_axis{0, 0, 0};
  double empty_cell_fraction = 0;
  double references_per_triangle = 0;
};

// Work one ray cost: boxes (or grid cells) visited and triangles tested.
struct RayCost {
  std::uint32_t nodes_visited = 0;
  std::uint32_t triangles_tested = 0;
};

class Accelerator {
 public:
  virtual ~Accelerator() = default;
  // Closest hit of each ray; hits.size() must equal rays.size().
  virtual void intersect(std::span<const Ray> rays, std::span<Hit> hits) const = 0;
  // Any hit: occluded[i] = 1 when ray i hits some triangle within [tmin, tmax].
  virtual void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const = 0;
  virtual AccelStats stats() const = 0;
  // Closest hit as intersect(), also counting each ray's work. A separately
  // compiled instance of the same traversal: the fast path pays nothing.
  virtual void intersect_counting(std::span<const Ray> rays, std::span<Hit> hits, std::span<RayCost> costs) const = 0;
  // Closest and any hit with a filter that sees each candidate hit
  // (rtaccel/hit_filter.hpp). Separately compiled, as intersect_counting, so
  // the unfiltered queries pay nothing for it. The library's structures all
  // implement them; an implementation without filters throws InvalidOptions.
  virtual void intersect_filtered(std::span<const Ray> rays, std::span<Hit> hits, const HitFilter& filter) const;
  virtual void occluded_filtered(std::span<const Ray> rays, std::span<std::uint8_t> occluded,
                                 const HitFilter& filter) const;

  // Refitting (rtaccel/bvh/refit.hpp): the structure follows the mesh's new
  // vertex positions and keeps its tree. Every BVH but bvh-sbvh can, and
  // naive; the grid cannot (its cells would have to be rebinned).
  virtual bool can_refit() const { return false; }
  // Refits to `mesh` and returns true; returns false and changes nothing
  // where it cannot: the structure cannot be refitted, or the mesh has other
  // triangles (another count, or a triangle that became valid or invalid),
  // which needs a new build. Not to be called while a query runs on this
  // accelerator. Afterwards stats().sah_cost is the refitted tree's cost.
  virtual bool refit(const TriangleMesh& mesh) {
    (void)mesh;
    return false;
  }
  // The structure as a .rtaccel file's bytes (rtaccel/saved_structure.hpp).
  // bvh4 and bvh8 can be saved; the others throw InvalidOptions.
  virtual std::vector<std::byte> save() const;
};

// Thrown for an unknown accelerator name or an option out of range.
class InvalidOptions : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The registered names, in the order the tools list them.
std::vector<std::string> accelerator_names();

// Builds the structure named by options.accel over the mesh's valid
// triangles (see TriangleMesh::validate). The mesh may be destroyed after
// (bvh8-compact keeps a copy of it).
std::unique_ptr<Accelerator> make_accelerator(const TriangleMesh& mesh, const BuildOptions& options);

// A compact wide BVH over the caller's mesh, without a copy of it: leaves
// hold triangle ids, and every leaf test reads the corners from the mesh
// (about a third of bvh8's bytes; the speed it costs is in
// docs/wide-bvh.md). The structure shares ownership of the mesh, which must
// not change while it lives (there is no refit: build anew). options.accel
// is bvh8 (or bvh8-compact); the answers are bvh8's to the bit. Compact
// structures cannot be saved.
std::unique_ptr<Accelerator> make_compact_accelerator(std::shared_ptr<const TriangleMesh> mesh,
                                                      const BuildOptions& options);

}  // namespace rtaccel
