// The forest: many instances of a few meshes standing on a square of
// ground, each with its own random turn, tilt, size and place, all moving a
// little every frame (a sway about their place and a slow turn); and the
// rays that look at it, since the bench's camera (which frames a mesh's
// whole box from outside) would see a thin slab from afar.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtaccel/mesh.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::bench {

struct ForestTree {
  std::uint32_t mesh = 0;
  Vec3f place;  // on the ground (y = 0)
  float yaw = 0, tilt = 0, tilt_direction = 0;  // radians
  float size = 1;  // the box diagonal in world units
  float phase = 0;  // of its sway
};

struct Forest {
  std::vector<TriangleMesh> meshes;
  std::vector<Aabb> mesh_bounds;
  TriangleMesh ground;  // two triangles at y = 0
  float side = 1;       // of the ground square, centred on the origin
  std::vector<ForestTree> trees;

  // Tree i's object-to-world transform at `frame` (frame 0: as placed).
  Transform3x4 transform(std::size_t tree, unsigned frame) const;
};

// `count` trees of the meshes (each mesh used about count / meshes.size()
// times), about 1.2 world units apart; placements from `seed`.
Forest make_forest(std::vector<TriangleMesh> meshes, std::size_t count, std::uint64_t seed);

// Camera rays (width x height, row 0 at the top): from above the ground's
// near edge looking across the forest, down at about 17 degrees, the
// horizon just below the top of the picture.
std::vector<Ray> forest_primary_rays(const Forest& forest, unsigned width, unsigned height);

// From each primary hit (through `hits`, at `frame`): a cosine-weighted
// diffuse bounce, or a ray toward the sun (any-hit, unbounded). A primary
// miss gives a ray straight down from high above a random point of the
// ground, so that every secondary ray does some work.
enum class ForestBounce { diffuse, shadow };
std::vector<Ray> forest_secondary_rays(const Forest& forest, unsigned frame, const std::vector<Ray>& primary,
                                       const std::vector<Hit>& hits, ForestBounce bounce, std::uint64_t seed);

}  // namespace rtaccel::bench
