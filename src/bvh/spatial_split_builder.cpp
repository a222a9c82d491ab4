// PLACEHOLDER (being written): builds with BinnedSahBuilder for now.
#include "rtaccel/bvh/spatial_split_builder.hpp"

#include "rtaccel/bvh/binned_sah_builder.hpp"

namespace rtaccel::bvh {

Bvh2 SpatialSplitBuilder::build(const TriangleMesh& mesh) const { return BinnedSahBuilder(options_).build(mesh); }

}  // namespace rtaccel::bvh
