// The animation's motions: where a mesh's vertices are at time t of the
// animation (0: the rest pose, 1: the last frame), independent of the number
// of frames, so a short run samples the same motion more coarsely.
//
//   twist   - the mesh twisted about its longest axis, the angle growing
//             along the axis and with t to one full turn between its ends:
//             smooth, every triangle keeps its neighbours, and yet the boxes
//             of a refitted tree turn and swell.
//   explode - every triangle with its own three vertices (a soup), flying
//             outward along the direction from the mesh's centre to its
//             centroid, each at its own speed: neighbours in the tree drift
//             apart, refit's worst case.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rtaccel/mesh.hpp"

namespace rtaccel::bench {

struct Motion {
  std::string name;
  TriangleMesh rest;  // the mesh at t = 0 (for explode: the soup)
  // The positions at time t, one per vertex of `rest`; `out` is resized.
  std::function<void(double t, std::vector<Vec3f>& out)> positions;
};

Motion twist_motion(const TriangleMesh& mesh);
// Speeds are uniform in [0.5, 1.5] mesh diagonals over the whole animation,
// drawn from `seed`.
Motion explode_motion(const TriangleMesh& mesh, std::uint64_t seed);

// "twist" or "explode"; throws std::invalid_argument for another name.
Motion make_motion(const std::string& name, const TriangleMesh& mesh, std::uint64_t seed);

}  // namespace rtaccel::bench
