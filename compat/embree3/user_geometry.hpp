// RTC_GEOMETRY_TYPE_USER on the core's UserGeometry: the application's
// bounds, intersect and occluded callbacks, called with Embree's argument
// structures (N = 1) from the core's walk.
#pragma once

#include "geometry.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::embree3 {

// The core geometry over `g`'s callbacks as they are now (a later change
// takes a commit of the geometry, which adds it to the core scene again);
// embree_id is the geometry's id in its scene, which the callbacks receive.
UserGeometry make_user_geometry(const Geometry& g, unsigned embree_id);

}  // namespace rtaccel::embree3
