// Binding buffers to geometries: rtcSetGeometryBuffer and its shared and new
// variants, rtcGetGeometryBufferData, rtcUpdateGeometryBuffer. The checks
// follow Embree's: 4-byte aligned offsets and strides, the element formats
// each buffer type takes, slots that exist, ranges inside their buffer.
#include <limits>

#include "errors.hpp"
#include "geometry.hpp"

using namespace rtaccel::embree3;

namespace {

std::size_t format_bytes(RTCFormat format) {
  if (format >= RTC_FORMAT_FLOAT && format <= RTC_FORMAT_FLOAT16) return 4 * (format - RTC_FORMAT_FLOAT + 1);
  if (format >= RTC_FORMAT_UINT && format <= RTC_FORMAT_UINT4) return 4 * (format - RTC_FORMAT_UINT + 1);
  return 0;
}

// Throws unless (type, slot, format) is a buffer this geometry can take.
void check_binding(const Geometry& g, RTCBufferType type, unsigned slot, RTCFormat format) {
  g.require_supported("buffers");
  if (g.type == RTC_GEOMETRY_TYPE_INSTANCE) fail(RTC_ERROR_INVALID_OPERATION, "an instance has no buffers");
  switch (type) {
    case RTC_BUFFER_TYPE_INDEX: {
      if (slot != 0) fail(RTC_ERROR_INVALID_OPERATION, "invalid index buffer slot " + std::to_string(slot));
      const RTCFormat expected = g.type == RTC_GEOMETRY_TYPE_QUAD ? RTC_FORMAT_UINT4 : RTC_FORMAT_UINT3;
      if (format != expected) fail(RTC_ERROR_INVALID_OPERATION, "invalid index buffer format");
      return;
    }
    case RTC_BUFFER_TYPE_VERTEX:
      if (slot >= g.time_step_count) fail(RTC_ERROR_INVALID_OPERATION, "invalid vertex buffer slot " + std::to_string(slot));
      if (format != RTC_FORMAT_FLOAT3) fail(RTC_ERROR_INVALID_OPERATION, "invalid vertex buffer format");
      return;
    case RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE:
      if (slot >= g.vertex_attribute_count)
        fail(RTC_ERROR_INVALID_OPERATION, "invalid vertex attribute buffer slot " + std::to_string(slot));
      if (format < RTC_FORMAT_FLOAT || format > RTC_FORMAT_FLOAT16)
        fail(RTC_ERROR_INVALID_OPERATION, "invalid vertex attribute buffer format");
      return;
    default:
      fail(RTC_ERROR_INVALID_ARGUMENT, "unknown buffer type " + std::to_string(int(type)) + " for " +
                                           type_feature_name(g.type));
  }
}

void check_layout(std::size_t offset, std::size_t stride) {
  if (offset % 4 != 0 || stride % 4 != 0) fail(RTC_ERROR_INVALID_OPERATION, "data must be 4 bytes aligned");
}

std::size_t span_bytes(RTCFormat format, std::size_t stride, std::size_t count) {
  if (count == 0) return 0;
  if (stride > 0 && count - 1 > (std::numeric_limits<std::size_t>::max() - format_bytes(format)) / stride)
    fail(RTC_ERROR_INVALID_ARGUMENT, "buffer range overflows");
  return (count - 1) * stride + format_bytes(format);
}

void bind(Geometry& g, RTCBufferType type, unsigned slot, BufferView view) {
  const BufferView* old = g.find_buffer(type, slot);
  // New positions for the same vertices can be refitted; anything else is a
  // new topology.
  const bool vertices_only = type == RTC_BUFFER_TYPE_VERTEX && old && old->count == view.count;
  g.buffers[{type, slot}] = std::move(view);
  if (!vertices_only) g.pending_topology = true;
}


}  // namespace

RTC_API void rtcSetGeometryBuffer(RTCGeometry handle, enum RTCBufferType type, unsigned int slot, enum RTCFormat format,
                                  RTCBuffer buffer_handle, size_t offset, size_t stride, size_t count) {
  with_geometry(handle, [&](Geometry& g) {
    Buffer& buffer = require(from_handle(buffer_handle), "buffer");
    if (buffer.device.get() != g.device.get()) fail(RTC_ERROR_INVALID_ARGUMENT, "buffer belongs to another device");
    check_binding(g, type, slot, format);
    check_layout(offset, stride);
    const std::size_t bytes = span_bytes(format, stride, count);
    if (offset > buffer.size || bytes > buffer.size - offset)
      fail(RTC_ERROR_INVALID_ARGUMENT, "buffer range out of bounds");
    bind(g, type, slot, BufferView{Ref<Buffer>(&buffer), format, offset, stride, count});
  });
}

RTC_API void rtcSetSharedGeometryBuffer(RTCGeometry handle, enum RTCBufferType type, unsigned int slot,
                                        enum RTCFormat format, const void* ptr, size_t offset, size_t stride,
                                        size_t count) {
  with_geometry(handle, [&](Geometry& g) {
    check_binding(g, type, slot, format);
    check_layout(offset, stride);
    if (ptr == nullptr && count != 0) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcSetSharedGeometryBuffer: NULL pointer");
    const std::size_t bytes = span_bytes(format, stride, count);
    // The application's memory, wrapped so that every binding is a buffer.
    Buffer* buffer = new Buffer(*g.device, const_cast<std::byte*>(static_cast<const std::byte*>(ptr)) + offset, bytes);
    Ref<Buffer> ref(buffer);
    buffer->release();  // `ref` holds the only reference
    bind(g, type, slot, BufferView{std::move(ref), format, 0, stride, count});
  });
}

RTC_API void* rtcSetNewGeometryBuffer(RTCGeometry handle, enum RTCBufferType type, unsigned int slot,
                                      enum RTCFormat format, size_t stride, size_t count) {
  void* result = nullptr;
  with_geometry(handle, [&](Geometry& g) {
    check_binding(g, type, slot, format);
    check_layout(0, stride);
    Buffer* buffer = new Buffer(*g.device, span_bytes(format, stride, count));
    Ref<Buffer> ref(buffer);
    buffer->release();
    result = buffer->data;
    bind(g, type, slot, BufferView{std::move(ref), format, 0, stride, count});
  });
  return result;
}

RTC_API void* rtcGetGeometryBufferData(RTCGeometry handle, enum RTCBufferType type, unsigned int slot) {
  void* result = nullptr;
  with_geometry(handle, [&](Geometry& g) {
    const BufferView* view = g.find_buffer(type, slot);
    if (view == nullptr) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcGetGeometryBufferData: no buffer bound at this type and slot");
    result = view->buffer->data + view->offset;
  });
  return result;
}

RTC_API void rtcUpdateGeometryBuffer(RTCGeometry handle, enum RTCBufferType type, unsigned int slot) {
  with_geometry(handle, [&](Geometry& g) {
    if (g.find_buffer(type, slot) == nullptr)
      fail(RTC_ERROR_INVALID_ARGUMENT, "rtcUpdateGeometryBuffer: no buffer bound at this type and slot");
    if (type != RTC_BUFFER_TYPE_VERTEX && type != RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE) g.pending_topology = true;
  });
}
