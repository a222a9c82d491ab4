// The buffer functions of rtcore_buffer.h.
#include "buffer.hpp"

#include <new>

#include "errors.hpp"

namespace rtaccel::embree3 {
namespace {
constexpr std::size_t kAlignment = 16, kPadding = 16;
// No request beyond this is honest: it would exceed any address space, and
// the padded size must not wrap around.
constexpr std::size_t kMaxBufferBytes = std::size_t{1} << 47;
}  // namespace

Buffer::Buffer(Device& device_, std::size_t bytes) : device(&device_), size(bytes), owned(true) {
  if (bytes > kMaxBufferBytes) fail(RTC_ERROR_OUT_OF_MEMORY, "rtcNewBuffer: size " + std::to_string(bytes) + " is too large");
  device->memory_changed(static_cast<std::ptrdiff_t>(bytes + kPadding));
  try {
    data = static_cast<std::byte*>(::operator new(bytes + kPadding, std::align_val_t(kAlignment)));
  } catch (...) {
    device->memory_changed(-static_cast<std::ptrdiff_t>(bytes + kPadding));
    throw;
  }
}

Buffer::Buffer(Device& device_, void* shared, std::size_t bytes)
    : device(&device_), data(static_cast<std::byte*>(shared)), size(bytes), owned(false) {}

Buffer::~Buffer() {
  if (!owned) return;
  ::operator delete(data, std::align_val_t(kAlignment));
  try {
    device->memory_changed(-static_cast<std::ptrdiff_t>(size + kPadding));
  } catch (...) {
    // Freeing never fails.
  }
}

}  // namespace rtaccel::embree3

using namespace rtaccel::embree3;

RTC_API RTCBuffer rtcNewBuffer(RTCDevice handle, size_t bytes) {
  Device* device = from_handle(handle);
  try {
    return to_handle(new Buffer(require(device, "device"), bytes));
  } catch (...) {
    report_current_exception(device);
    return nullptr;
  }
}

RTC_API RTCBuffer rtcNewSharedBuffer(RTCDevice handle, void* ptr, size_t bytes) {
  Device* device = from_handle(handle);
  try {
    require(device, "device");
    if (ptr == nullptr && bytes != 0) fail(RTC_ERROR_INVALID_ARGUMENT, "rtcNewSharedBuffer: NULL pointer");
    return to_handle(new Buffer(*device, ptr, bytes));
  } catch (...) {
    report_current_exception(device);
    return nullptr;
  }
}

RTC_API void* rtcGetBufferData(RTCBuffer handle) {
  try {
    return require(from_handle(handle), "buffer").data;
  } catch (...) {
    report_current_exception(nullptr);
    return nullptr;
  }
}

RTC_API void rtcRetainBuffer(RTCBuffer handle) {
  try {
    require(from_handle(handle), "buffer").retain();
  } catch (...) {
    report_current_exception(nullptr);
  }
}

RTC_API void rtcReleaseBuffer(RTCBuffer handle) {
  try {
    require(from_handle(handle), "buffer").release();
  } catch (...) {
    report_current_exception(nullptr);
  }
}
