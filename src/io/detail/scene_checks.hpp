// Checks shared by the two scene-file readers (scene_file.cpp and
// scene_import.cpp). Internal: not installed.
#pragma once

#include <optional>
#include <string>

#include "rtaccel/scene.hpp"

namespace rtaccel::io::detail {

// Why Scene::add_instance would refuse the transform ("is singular", ...),
// or nullopt. The readers check it themselves so that the message can name
// the file and the instance or node; the criterion is the core's
// (src/scene/affine.cpp): finite elements, a determinant that is not tiny
// next to the cube of the largest linear element, an inverse in float range.
std::optional<std::string> transform_problem(const Transform3x4& object_to_world);

}  // namespace rtaccel::io::detail
