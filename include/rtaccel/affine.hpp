// Checks and inverts instance transforms, in double: a float inverse of a
// nearly singular matrix would put rays anywhere.
#pragma once

#include <optional>
#include <string>

#include "rtaccel/scene.hpp"

namespace rtaccel::affine {

// Why the transform cannot place an instance ("has a NaN or infinite
// element", "is singular"), or nullopt when it can.
std::optional<std::string> transform_problem(const Transform3x4& object_to_world);

// The inverse (world to object); transform_problem must have passed.
Transform3x4 inverse(const Transform3x4& object_to_world);

// The world box of an object-space box: its eight corners transformed in
// double, widened by the rounding a float transform of a ray incurs.
Aabb world_bounds(const Transform3x4& object_to_world, const Aabb& object_bounds);

}  // namespace rtaccel::affine
