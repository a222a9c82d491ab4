// A diagnostic LD_PRELOAD library: it writes every error a libembree3 reports
// (code and message) to the file named by $COMPAT_ERROR_LOG, so a failing
// embree_verify case can be told why it failed. embree_verify itself throws
// the message away (its error handler throws, its test runner catches
// everything), and most of its tests only poll rtcGetDeviceError.
//
// It sits in front of the library: rtcNewDevice installs the tracing error
// function on each new device, and rtcSetDeviceErrorFunction keeps the
// program's own function, called after the trace line, so the program's
// behaviour is unchanged. Used by scripts/embree-compat-check.sh only:
//   g++ -shared -fPIC -O1 error_trace_shim.cpp -o error_trace.so -ldl
#include <dlfcn.h>
#include <embree3/rtcore.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

namespace {

struct ProgramHandler {
  RTCErrorFunction function = nullptr;
  void* user = nullptr;
};

std::mutex handlers_mutex;
std::map<RTCDevice, ProgramHandler> handlers;  // never freed: lives as long as the process

template <typename Function>
Function next_definition(const char* name) {
  void* symbol = dlsym(RTLD_NEXT, name);
  if (symbol == nullptr) {
    std::fprintf(stderr, "error_trace_shim: no %s after the shim\n", name);
    std::abort();
  }
  return reinterpret_cast<Function>(symbol);
}

const char* code_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
  }
  return "RTC_ERROR_?";
}

void trace_error(void* device_ptr, RTCError code, const char* message) {
  if (const char* path = std::getenv("COMPAT_ERROR_LOG")) {
    if (std::FILE* log = std::fopen(path, "a")) {
      std::fprintf(log, "%s: %s\n", code_name(code), message ? message : "(no message)");
      std::fclose(log);
    }
  }
  ProgramHandler handler;
  {
    std::lock_guard lock(handlers_mutex);
    handler = handlers[static_cast<RTCDevice>(device_ptr)];
  }
  if (handler.function != nullptr) handler.function(handler.user, code, message);  // may throw: embree_verify's does
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) RTCDevice rtcNewDevice(const char* config) {
  static const auto real_new = next_definition<RTCDevice (*)(const char*)>("rtcNewDevice");
  static const auto real_set =
      next_definition<void (*)(RTCDevice, RTCErrorFunction, void*)>("rtcSetDeviceErrorFunction");
  RTCDevice device = real_new(config);
  if (device != nullptr) real_set(device, trace_error, device);
  return device;
}

__attribute__((visibility("default"))) void rtcSetDeviceErrorFunction(RTCDevice device, RTCErrorFunction function,
                                                                     void* user) {
  static const auto real_set =
      next_definition<void (*)(RTCDevice, RTCErrorFunction, void*)>("rtcSetDeviceErrorFunction");
  {
    std::lock_guard lock(handlers_mutex);
    handlers[device] = ProgramHandler{function, user};
  }
  real_set(device, trace_error, device);
}

}  // extern "C"
