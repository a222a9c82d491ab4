// Affine instance transforms and their Embree storage formats
// (doc/src/api/rtcSetGeometryTransform.md, rtcSetGeometryTransformQuaternion.md).
#pragma once

#include <embree3/rtcore.h>

#include "rtaccel/geometry.hpp"
#include "rtaccel/scene.hpp"

namespace rtaccel::embree3 {

// x' = L x + p, stored as the 3x4 row-major matrix [L | p].
struct Affine3 {
  float m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};

  Vec3f point(Vec3f x) const {
    return {m[0][0] * x.x + m[0][1] * x.y + m[0][2] * x.z + m[0][3],
            m[1][0] * x.x + m[1][1] * x.y + m[1][2] * x.z + m[1][3],
            m[2][0] * x.x + m[2][1] * x.y + m[2][2] * x.z + m[2][3]};
  }
  Vec3f vector(Vec3f x) const {
    return {m[0][0] * x.x + m[0][1] * x.y + m[0][2] * x.z, m[1][0] * x.x + m[1][1] * x.y + m[1][2] * x.z,
            m[2][0] * x.x + m[2][1] * x.y + m[2][2] * x.z};
  }
};

// The same map as the core's row-major 3x4.
Transform3x4 to_core_transform(const Affine3& a);

// Throws INVALID_OPERATION (as Embree does) for a format that is not one of Embree's three
// transform formats (3x4 row major, 3x4 column major, 4x4 column major).
Affine3 read_transform(RTCFormat format, const void* data);
void write_transform(const Affine3& a, RTCFormat format, void* data);
// T * R * S: translation, rotation by the (normalized) quaternion, and the
// upper-triangular scale/skew/shift matrix.
Affine3 quaternion_transform(const RTCQuaternionDecomposition& qd);

}  // namespace rtaccel::embree3
