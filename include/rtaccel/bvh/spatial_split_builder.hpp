// Spatial-split BVH builder (SBVH), after Stich, Friedrich and Dietrich 2009,
// "Spatial splits in bounding volume hierarchies".
//
// The tree is built over references: a triangle id with a box that bounds the
// part of the triangle the reference stands for. At each node the builder
// weighs three choices by the surface area heuristic: a binned object split
// (Wald 2007, exactly as BinnedSahBuilder makes it), a binned spatial split
// (a plane through the node's box; a reference whose triangle crosses the
// plane goes to both children, each with the box of its clipped part), and a
// leaf. Spatial splits are only tried where the best object split's children
// overlap (by more than alpha = 1e-5 of the root's area, as in the paper), and
// a triangle that straddles the chosen plane is kept whole on one side where
// that is cheaper ("reference unsplitting", §4.4 of the paper).
//
// The extra references are bounded: at most spatial_split_budget * (valid
// triangles) of them over the whole tree. With a budget of 0 the builder
// makes exactly the tree BinnedSahBuilder makes.
#pragma once

#include "rtaccel/accelerator.hpp"
#include "rtaccel/bvh/bvh2.hpp"

namespace rtaccel::bvh {

class SpatialSplitBuilder {
 public:
  // Uses everything BinnedSahBuilder uses, spatial_split_budget, and threads
  // (subtrees are built concurrently; the tree is the same for every count).
  explicit SpatialSplitBuilder(const BuildOptions& options) : options_(options) {}
  // A triangle may appear in several leaves: Bvh2::triangle_ids repeats it.
  Bvh2 build(const TriangleMesh& mesh) const;

 private:
  BuildOptions options_;
};

// The box of the part of `triangle` whose coordinate on `axis` lies in
// [lo, hi] (lo may be -infinity and hi +infinity), or an empty box where the
// triangle does not reach the slab. Conservative: the box holds every exact
// point of that part (coordinates off the split axis are rounded outward),
// and on `axis` it never reaches outside [lo, hi]. The vertices must be finite.
Aabb clip_triangle_to_slab(const TriangleVertices& triangle, int axis, float lo, float hi);
// The box of the triangle's section with the plane coordinate[axis] = plane
// (a segment, a point, or the whole triangle if it lies in the plane), or an
// empty box; conservative in the same way. The part of a triangle in a slab
// has the box of its vertices inside the slab and of its two plane sections,
// which is how the builder bins a triangle into many slabs at once.
Aabb triangle_plane_section(const TriangleVertices& triangle, int axis, float plane);

}  // namespace rtaccel::bvh
