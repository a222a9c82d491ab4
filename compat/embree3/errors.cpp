#include "errors.hpp"

#include <new>

#include "device.hpp"

namespace rtaccel::embree3 {
namespace {
thread_local RTCError global_error = RTC_ERROR_NONE;
}

void report_error(Device* device, RTCError code, const char* message) noexcept {
  if (device == nullptr) {
    if (global_error == RTC_ERROR_NONE) global_error = code;
    return;
  }
  RTCErrorFunction function = nullptr;
  void* user = nullptr;
  try {
    std::lock_guard lock(device->mutex);
    RTCError& pending = device->pending_errors[std::this_thread::get_id()];
    if (pending == RTC_ERROR_NONE) pending = code;
    function = device->error_function;
    user = device->error_user;
  } catch (...) {
    // The map could not grow: the callback still hears of the error.
  }
  if (function) function(user, code, message);
}

void report_current_exception(Device* device) noexcept {
  try {
    throw;
  } catch (const ApiError& error) {
    report_error(device, error.code(), error.what());
  } catch (const std::bad_alloc&) {
    report_error(device, RTC_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& error) {
    report_error(device, RTC_ERROR_UNKNOWN, error.what());
  } catch (...) {
    report_error(device, RTC_ERROR_UNKNOWN, "unknown exception");
  }
}

RTCError take_global_error() noexcept {
  const RTCError code = global_error;
  global_error = RTC_ERROR_NONE;
  return code;
}

}  // namespace rtaccel::embree3
