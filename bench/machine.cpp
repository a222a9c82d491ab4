// The machine and build a bench ran on, for bench.json.
#include <sys/utsname.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include <oneapi/tbb/version.h>

#include "bench/embree_tracer.hpp"
#include "bench/machine.hpp"

#ifndef RTACCEL_BUILD_TYPE
#define RTACCEL_BUILD_TYPE "unknown"
#endif
#ifndef RTACCEL_CXX_FLAGS
#define RTACCEL_CXX_FLAGS "unknown"
#endif

namespace rtaccel::bench {
namespace {

std::string trim(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  const std::size_t last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

struct CpuInfo {
  std::string model = "unknown";
  unsigned physical_cores = 0;  // 0: unknown
};

// /proc/cpuinfo: the first "model name", and the sum over packages of "cpu cores".
CpuInfo read_cpuinfo() {
  CpuInfo info;
  std::ifstream file("/proc/cpuinfo");
  std::string line;
  std::string physical_id = "0";
  std::set<std::string> packages;
  unsigned cores = 0;
  while (std::getline(file, line)) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = trim(line.substr(0, colon));
    const std::string value = trim(line.substr(colon + 1));
    if (key == "model name" && info.model == "unknown") info.model = value;
    if (key == "physical id") physical_id = value;
    if (key == "cpu cores" && packages.insert(physical_id).second) cores += unsigned(std::stoul(value));
  }
  info.physical_cores = cores;
  return info;
}

std::string compiler() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("g++ ") + __VERSION__;
#else
  return "unknown";
#endif
}

}  // namespace

Json load_average() {
  std::ifstream in("/proc/loadavg");
  double one_minute = 0;
  if (!(in >> one_minute)) return nullptr;
  return one_minute;
}

std::string utc_timestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

Json machine_json(unsigned threads) {
  const CpuInfo cpu = read_cpuinfo();
  Json machine;
  machine["cpu_model"] = cpu.model;
  machine["logical_cpus"] = std::thread::hardware_concurrency();
  if (cpu.physical_cores > 0) {
    machine["physical_cores"] = cpu.physical_cores;
  } else {
    machine["physical_cores"] = nullptr;
  }
  machine["threads"] = threads;
  utsname system{};
  if (uname(&system) == 0) {
    machine["os"] = std::string(system.sysname) + " " + system.release + " " + system.machine;
  }
  machine["compiler"] = compiler();
  machine["build_type"] = RTACCEL_BUILD_TYPE;
  machine["cxx_flags"] = trim(RTACCEL_CXX_FLAGS);
  machine["tbb_version"] = std::to_string(TBB_VERSION_MAJOR) + "." + std::to_string(TBB_VERSION_MINOR);
  machine["embree_version"] = embree_available() ? Json(embree_version()) : Json(nullptr);
  return machine;
}

}  // namespace rtaccel::bench
