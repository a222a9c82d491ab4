#include "transform.hpp"

#include <cmath>
#include <limits>

#include "errors.hpp"

namespace rtaccel::embree3 {

Transform3x4 to_core_transform(const Affine3& a) {
  Transform3x4 t;
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 4; ++column) t.m[row * 4 + column] = a.m[row][column];
  return t;
}

Affine3 read_transform(RTCFormat format, const void* data) {
  if (data == nullptr) fail(RTC_ERROR_INVALID_ARGUMENT, "transform: NULL matrix");
  const float* f = static_cast<const float*>(data);
  Affine3 a;
  switch (format) {
    case RTC_FORMAT_FLOAT3X4_ROW_MAJOR:
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) a.m[r][c] = f[4 * r + c];
      return a;
    case RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR:
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) a.m[r][c] = f[3 * c + r];
      return a;
    case RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR:
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) a.m[r][c] = f[4 * c + r];
      return a;
    default:
      fail(RTC_ERROR_INVALID_OPERATION, "transform: invalid matrix format " + std::to_string(int(format)));
  }
}

void write_transform(const Affine3& a, RTCFormat format, void* data) {
  if (data == nullptr) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcGetGeometryTransform: NULL matrix");
  float* f = static_cast<float*>(data);
  switch (format) {
    case RTC_FORMAT_FLOAT3X4_ROW_MAJOR:
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) f[4 * r + c] = a.m[r][c];
      return;
    case RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR:
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) f[3 * c + r] = a.m[r][c];
      return;
    case RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR:
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) f[4 * c + r] = a.m[r][c];
      f[3] = f[7] = f[11] = 0.0f;
      f[15] = 1.0f;
      return;
    default:
      fail(RTC_ERROR_INVALID_OPERATION, "rtcGetGeometryTransform: invalid matrix format " + std::to_string(int(format)));
  }
}

Affine3 quaternion_transform(const RTCQuaternionDecomposition& qd) {
  // S: scale, skew and shift (upper triangular, applied first).
  const double s[3][4] = {{qd.scale_x, qd.skew_xy, qd.skew_xz, qd.shift_x},
                          {0, qd.scale_y, qd.skew_yz, qd.shift_y},
                          {0, 0, qd.scale_z, qd.shift_z}};
  double r = qd.quaternion_r, i = qd.quaternion_i, j = qd.quaternion_j, k = qd.quaternion_k;
  const double norm = std::sqrt(r * r + i * i + j * j + k * k);
  if (norm > 0) { r /= norm; i /= norm; j /= norm; k /= norm; }
  // Rotation matrix of the unit quaternion r + i*I + j*J + k*K.
  const double rot[3][3] = {{1 - 2 * (j * j + k * k), 2 * (i * j - r * k), 2 * (i * k + r * j)},
                            {2 * (i * j + r * k), 1 - 2 * (i * i + k * k), 2 * (j * k - r * i)},
                            {2 * (i * k - r * j), 2 * (j * k + r * i), 1 - 2 * (i * i + j * j)}};
  const double t[3] = {qd.translation_x, qd.translation_y, qd.translation_z};
  Affine3 a;
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 4; ++c) {
      double sum = c == 3 ? t[row] : 0.0;
      for (int n = 0; n < 3; ++n) sum += rot[row][n] * s[n][c];
      a.m[row][c] = static_cast<float>(sum);
    }
  return a;
}

}  // namespace rtaccel::embree3
