// rtcInterpolate and rtcInterpolateN for triangle and quad geometries
// (doc/src/api/rtcInterpolate.md). A triangle is linear in (u, v):
// P = (1-u-v) p0 + u p1 + v p2. A quad is its two triangles, as the
// intersector splits it: (p0, p1, p3) where u + v <= 1, otherwise (p2, p3, p1)
// in the mirrored coordinates (1-u, 1-v); second derivatives are zero.
#include <cstring>

#include "errors.hpp"
#include "geometry.hpp"

using namespace rtaccel::embree3;

namespace {

struct Corners {
  const std::byte* p[3];
  float u, v;
  float sign;  // derivatives on the mirrored half of a quad change sign
};

Corners corners(const Geometry& g, const BufferView& values, unsigned prim, float u, float v) {
  const BufferView* index = g.find_buffer(RTC_BUFFER_TYPE_INDEX, 0);
  if (index == nullptr) fail(RTC_ERROR_INVALID_OPERATION, "rtcInterpolate: geometry has no index buffer");
  if (prim >= index->count) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcInterpolate: primitive ID out of range");
  const bool quad = g.type == RTC_GEOMETRY_TYPE_QUAD;
  std::uint32_t ids[4] = {0, 0, 0, 0};
  std::memcpy(ids, index->element(prim), (quad ? 4 : 3) * sizeof(std::uint32_t));
  for (int c = 0; c < (quad ? 4 : 3); ++c)
    if (ids[c] >= values.count) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcInterpolate: vertex index out of range");
  Corners result{};
  if (!quad || u + v <= 1.0f) {
    const int order[3] = {0, 1, quad ? 3 : 2};
    for (int c = 0; c < 3; ++c) result.p[c] = values.element(ids[order[c]]);
    result.u = u;
    result.v = v;
    result.sign = 1.0f;
  } else {
    const int order[3] = {2, 3, 1};
    for (int c = 0; c < 3; ++c) result.p[c] = values.element(ids[order[c]]);
    result.u = 1.0f - u;
    result.v = 1.0f - v;
    result.sign = -1.0f;
  }
  return result;
}

float load(const std::byte* p, unsigned k) {
  float x;
  std::memcpy(&x, p + 4 * k, sizeof x);
  return x;
}

// Writes value k of every requested output at `slot` (stride between lanes).
void interpolate_one(const Geometry& g, RTCBufferType type, unsigned slot, unsigned prim, float u, float v,
                     unsigned value_count, float* P, float* dPdu, float* dPdv, float* ddPdudu, float* ddPdvdv,
                     float* ddPdudv, std::size_t lane, std::size_t lanes) {
  g.require_supported("rtcInterpolate");
  if (g.type == RTC_GEOMETRY_TYPE_INSTANCE) fail(RTC_ERROR_INVALID_OPERATION, "rtcInterpolate: instances have no vertices");
  if (type != RTC_BUFFER_TYPE_VERTEX && type != RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE)
    fail(RTC_ERROR_INVALID_ARGUMENT, "rtcInterpolate: buffer type must be VERTEX or VERTEX_ATTRIBUTE");
  const BufferView* values = g.find_buffer(type, slot);
  if (values == nullptr) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcInterpolate: no buffer bound at this type and slot");
  const std::size_t element_floats = values->format >= RTC_FORMAT_FLOAT && values->format <= RTC_FORMAT_FLOAT16
                                         ? std::size_t(values->format - RTC_FORMAT_FLOAT + 1)
                                         : 0;
  if (value_count > element_floats)
    fail(RTC_ERROR_INVALID_ARGUMENT, "rtcInterpolate: valueCount exceeds the buffer's element size");
  const Corners c = corners(g, *values, prim, u, v);
  const float w = 1.0f - c.u - c.v;
  for (unsigned k = 0; k < value_count; ++k) {
    const float p0 = load(c.p[0], k), p1 = load(c.p[1], k), p2 = load(c.p[2], k);
    const std::size_t at = k * lanes + lane;
    if (P) P[at] = w * p0 + c.u * p1 + c.v * p2;
    if (dPdu) dPdu[at] = c.sign * (p1 - p0);
    if (dPdv) dPdv[at] = c.sign * (p2 - p0);
    if (ddPdudu) ddPdudu[at] = 0.0f;
    if (ddPdvdv) ddPdvdv[at] = 0.0f;
    if (ddPdudv) ddPdudv[at] = 0.0f;
  }
}

}  // namespace

RTC_API void rtcInterpolate(const struct RTCInterpolateArguments* args) {
  Geometry* g = args ? from_handle(args->geometry) : nullptr;
  try {
    require(args, "arguments");
    require(g, "geometry");
    interpolate_one(*g, args->bufferType, args->bufferSlot, args->primID, args->u, args->v, args->valueCount, args->P,
                    args->dPdu, args->dPdv, args->ddPdudu, args->ddPdvdv, args->ddPdudv, 0, 1);
  } catch (...) {
    report_current_exception(g ? g->device.get() : nullptr);
  }
}

// Outputs are structure of arrays: value k of lane i at [k * N + i].
RTC_API void rtcInterpolateN(const struct RTCInterpolateNArguments* args) {
  Geometry* g = args ? from_handle(args->geometry) : nullptr;
  try {
    require(args, "arguments");
    require(g, "geometry");
    require_pointer(args->primIDs, "primIDs");
    require_pointer(args->u, "u");
    require_pointer(args->v, "v");
    const int* valid = static_cast<const int*>(args->valid);
    for (unsigned i = 0; i < args->N; ++i) {
      if (valid && valid[i] == 0) continue;
      interpolate_one(*g, args->bufferType, args->bufferSlot, args->primIDs[i], args->u[i], args->v[i],
                      args->valueCount, args->P, args->dPdu, args->dPdv, args->ddPdudu, args->ddPdvdv,
                      args->ddPdudv, i, args->N);
    }
  } catch (...) {
    report_current_exception(g ? g->device.get() : nullptr);
  }
}
