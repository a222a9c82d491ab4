// Error reporting with Embree 3's semantics (doc/src/api/rtcGetDeviceError.md):
// each thread keeps one pending error code per device, the first error stays
// until rtcGetDeviceError reads and clears it, and every error also goes to
// the device's error callback with a message. Errors without a device (a null
// handle, a failed rtcNewDevice) go to a per-thread code read by
// rtcGetDeviceError(NULL).
#pragma once

#include <embree3/rtcore.h>

#include <stdexcept>
#include <string>

namespace rtaccel::embree3 {

struct Device;

// Thrown inside an API function; the function's catch turns it into an error
// report on the right device.
class ApiError : public std::runtime_error {
 public:
  ApiError(RTCError code, const std::string& message) : std::runtime_error(message), code_(code) {}
  RTCError code() const { return code_; }

 private:
  RTCError code_;
};

// Records the error for the calling thread and calls the device's callback.
void report_error(Device* device, RTCError code, const char* message) noexcept;
// Call from inside a catch block: maps the active exception to an error.
void report_current_exception(Device* device) noexcept;
// The calling thread's pending error without a device, cleared on read.
RTCError take_global_error() noexcept;

[[noreturn]] inline void fail(RTCError code, const std::string& message) { throw ApiError(code, message); }

// The error Embree gives for a feature this library does not implement.
[[noreturn]] inline void fail_unsupported(const std::string& feature) {
  fail(RTC_ERROR_INVALID_OPERATION, "rtaccel embree3: " + feature + " is not supported");
}

inline void require_pointer(const void* pointer, const char* what) {
  if (pointer == nullptr) fail(RTC_ERROR_INVALID_ARGUMENT, std::string("invalid argument: ") + what + " is NULL");
}

template <class T>
T& require(T* object, const char* what) {
  require_pointer(object, what);
  return *object;
}

}  // namespace rtaccel::embree3
