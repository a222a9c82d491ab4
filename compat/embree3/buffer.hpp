// RTCBuffer: memory owned by the library (rtcNewBuffer) or by the
// application (rtcNewSharedBuffer, rtcSetSharedGeometryBuffer).
#pragma once

#include <embree3/rtcore.h>

#include <cstddef>

#include "device.hpp"
#include "ref_counted.hpp"

namespace rtaccel::embree3 {

struct Buffer final : RefCounted {
  // Owned memory of `bytes` bytes, 16-byte aligned and padded by 16 bytes as
  // Embree's are (its docs promise that the last element may be read with a
  // 16-byte load).
  Buffer(Device& device, std::size_t bytes);
  // The application's memory, used in place.
  Buffer(Device& device, void* shared, std::size_t bytes);
  ~Buffer() override;

  Ref<Device> device;
  std::byte* data = nullptr;
  std::size_t size = 0;
  bool owned = false;
};

inline Buffer* from_handle(RTCBuffer handle) { return reinterpret_cast<Buffer*>(handle); }
inline RTCBuffer to_handle(Buffer* buffer) { return reinterpret_cast<RTCBuffer>(buffer); }

}  // namespace rtaccel::embree3
