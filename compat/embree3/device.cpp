// The device functions of rtcore_device.h.
#include "device.hpp"

#include <cctype>
#include <charconv>
#include <string_view>

#include "errors.hpp"

namespace rtaccel::embree3 {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

int parse_int(std::string_view key, std::string_view value) {
  int result = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), result);
  if (ec != std::errc() || end != value.data() + value.size() || result < 0)
    fail(RTC_ERROR_INVALID_ARGUMENT, "device config: invalid value '" + std::string(value) + "' for '" +
                                         std::string(key) + "'");
  return result;
}

int arena_threads(unsigned threads) {
  return threads == 0 ? tbb::task_arena::automatic : static_cast<int>(threads);
}

}  // namespace

DeviceConfig parse_device_config(const char* config) {
  DeviceConfig result;
  if (config == nullptr) return result;
  std::string_view rest(config);
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = trim(rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const std::size_t equals = item.find('=');
    if (equals == std::string_view::npos) continue;  // a bare word: nothing we know
    const std::string_view key = trim(item.substr(0, equals)), value = trim(item.substr(equals + 1));
    // A thread count beyond any real machine is a typo, not a request.
    if (key == "threads") result.threads = static_cast<unsigned>(std::min(parse_int(key, value), 4096));
    else if (key == "verbose") result.verbose = parse_int(key, value);
  }
  return result;
}

Device::Device(const DeviceConfig& config_) : config(config_), arena(arena_threads(config_.threads)) {}

void Device::memory_changed(std::ptrdiff_t bytes) {
  RTCMemoryMonitorFunction function;
  void* user;
  {
    std::lock_guard lock(mutex);
    function = memory_function;
    user = memory_user;
  }
  if (function == nullptr || bytes == 0) return;
  if (!function(user, bytes, /*post=*/false) && bytes > 0) {
    function(user, -bytes, /*post=*/true);
    fail(RTC_ERROR_OUT_OF_MEMORY, "memory monitor callback refused the allocation");
  }
}

}  // namespace rtaccel::embree3

using namespace rtaccel::embree3;

RTC_API RTCDevice rtcNewDevice(const char* config) {
  try {
    return to_handle(new Device(parse_device_config(config)));
  } catch (...) {
    report_current_exception(nullptr);
    return nullptr;
  }
}

RTC_API void rtcRetainDevice(RTCDevice handle) {
  try {
    require(from_handle(handle), "device").retain();
  } catch (...) {
    report_current_exception(nullptr);
  }
}

RTC_API void rtcReleaseDevice(RTCDevice handle) {
  try {
    require(from_handle(handle), "device").release();
  } catch (...) {
    report_current_exception(nullptr);
  }
}

RTC_API ssize_t rtcGetDeviceProperty(RTCDevice handle, enum RTCDeviceProperty property) {
  Device* device = from_handle(handle);
  try {
    require(device, "device");
    switch (property) {
      case RTC_DEVICE_PROPERTY_VERSION: return RTC_VERSION;
      case RTC_DEVICE_PROPERTY_VERSION_MAJOR: return RTC_VERSION_MAJOR;
      case RTC_DEVICE_PROPERTY_VERSION_MINOR: return RTC_VERSION_MINOR;
      case RTC_DEVICE_PROPERTY_VERSION_PATCH: return RTC_VERSION_PATCH;
      // Packets and streams are answered ray by ray: they work, but nothing
      // about them is native.
      case RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED: return 0;
      case RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED: return 0;
      case RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED: return 0;
      case RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED: return 1;
      case RTC_DEVICE_PROPERTY_BACKFACE_CULLING_CURVES_ENABLED: return 0;
      case RTC_DEVICE_PROPERTY_RAY_MASK_SUPPORTED: return 1;
      case RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED: return 0;
      case RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED: return 1;
      case RTC_DEVICE_PROPERTY_IGNORE_INVALID_RAYS_ENABLED: return 0;
      case RTC_DEVICE_PROPERTY_COMPACT_POLYS_ENABLED: return 0;
      case RTC_DEVICE_PROPERTY_TRIANGLE_GEOMETRY_SUPPORTED: return 1;
      case RTC_DEVICE_PROPERTY_QUAD_GEOMETRY_SUPPORTED: return 1;
      case RTC_DEVICE_PROPERTY_SUBDIVISION_GEOMETRY_SUPPORTED: return 0;
      case RTC_DEVICE_PROPERTY_CURVE_GEOMETRY_SUPPORTED: return 0;
      case RTC_DEVICE_PROPERTY_USER_GEOMETRY_SUPPORTED: return 1;
      case RTC_DEVICE_PROPERTY_POINT_GEOMETRY_SUPPORTED: return 0;
      case RTC_DEVICE_PROPERTY_TASKING_SYSTEM: return 1;  // 1: TBB
      case RTC_DEVICE_PROPERTY_JOIN_COMMIT_SUPPORTED: return 1;
      case RTC_DEVICE_PROPERTY_PARALLEL_COMMIT_SUPPORTED: return 1;
    }
    // Any other value reads as 0 without an error, as real Embree does:
    // embree_verify probes Embree's internal debug properties at start-up.
  } catch (...) {
    report_current_exception(device);
  }
  return 0;
}

RTC_API void rtcSetDeviceProperty(RTCDevice handle, const enum RTCDeviceProperty property, ssize_t) {
  Device* device = from_handle(handle);
  try {
    require(device, "device");
    fail(RTC_ERROR_INVALID_ARGUMENT, "rtcSetDeviceProperty: property " + std::to_string(int(property)) +
                                         " is not writable");
  } catch (...) {
    report_current_exception(device);
  }
}

RTC_API enum RTCError rtcGetDeviceError(RTCDevice handle) {
  Device* device = from_handle(handle);
  if (device == nullptr) return take_global_error();
  std::lock_guard lock(device->mutex);
  const auto found = device->pending_errors.find(std::this_thread::get_id());
  if (found == device->pending_errors.end()) return RTC_ERROR_NONE;
  const RTCError code = found->second;
  device->pending_errors.erase(found);
  return code;
}

RTC_API void rtcSetDeviceErrorFunction(RTCDevice handle, RTCErrorFunction function, void* user) {
  Device* device = from_handle(handle);
  try {
    require(device, "device");
    std::lock_guard lock(device->mutex);
    device->error_function = function;
    device->error_user = user;
  } catch (...) {
    report_current_exception(device);
  }
}

RTC_API void rtcSetDeviceMemoryMonitorFunction(RTCDevice handle, RTCMemoryMonitorFunction function, void* user) {
  Device* device = from_handle(handle);
  try {
    require(device, "device");
    std::lock_guard lock(device->mutex);
    device->memory_function = function;
    device->memory_user = user;
  } catch (...) {
    report_current_exception(device);
  }
}
