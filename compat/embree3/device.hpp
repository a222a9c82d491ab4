// RTCDevice: configuration, error state and callbacks, and the thread pool
// scene commits run in.
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>

#include <tbb/task_arena.h>

#include "ref_counted.hpp"

namespace rtaccel::embree3 {

struct DeviceConfig {
  unsigned threads = 0;  // 0: all hardware threads
  int verbose = 0;
};

// Parses Embree's "key=value,key=value" configuration string. Unknown keys
// are ignored as Embree ignores them; a malformed value of a known key is an
// error (thrown as ApiError).
DeviceConfig parse_device_config(const char* config);

struct Device final : RefCounted {
  explicit Device(const DeviceConfig& config);

  DeviceConfig config;
  tbb::task_arena arena;

  std::mutex mutex;  // guards everything below
  RTCErrorFunction error_function = nullptr;
  void* error_user = nullptr;
  RTCMemoryMonitorFunction memory_function = nullptr;
  void* memory_user = nullptr;
  std::unordered_map<std::thread::id, RTCError> pending_errors;

  // Tells the memory monitor about `bytes` allocated (> 0) or freed (< 0).
  // Throws OUT_OF_MEMORY when the monitor refuses an allocation.
  void memory_changed(std::ptrdiff_t bytes);
};

inline Device* from_handle(RTCDevice handle) { return reinterpret_cast<Device*>(handle); }
inline RTCDevice to_handle(Device* device) { return reinterpret_cast<RTCDevice>(device); }

}  // namespace rtaccel::embree3
