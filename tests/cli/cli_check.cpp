// Helper for the CLI tests (cli_test.sh): checks files the CLI wrote.
//
//   cli_check compare-hits REF.hits OTHER.hits   closest hits agree (ties aside)
//   cli_check same-hits A.hits B.hits            records bitwise equal
//   cli_check trace-json FILE RAYS QUERY REPEAT  FILE is one JSON line of `rtaccel trace`
//   cli_check info-json FILE TRIANGLES           FILE is one JSON object of `rtaccel info --json`
//
// Exit 0 when the check passes, 1 (with the reason on stderr) when not.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rtaccel/io/ray_files.hpp"

namespace {

int fail(const std::string& why) {
  std::cerr << "cli_check: " << why << '\n';
  return 1;
}

bool close_t(float a, float b) {
  if (a == b) return true;
  return std::fabs(a - b) <= 1e-6f * std::max(std::fabs(a), std::fabs(b));
}

int compare_hits(const std::string& ref_file, const std::string& other_file) {
  const std::vector<rtaccel::Hit> ref = rtaccel::io::read_hits(ref_file);
  const std::vector<rtaccel::Hit> other = rtaccel::io::read_hits(other_file);
  if (ref.size() != other.size()) {
    return fail(other_file + " has " + std::to_string(other.size()) + " hits, " + ref_file +
                " has " + std::to_string(ref.size()));
  }
  std::size_t bad = 0, hits = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const rtaccel::Hit& a = ref[i];
    const rtaccel::Hit& b = other[i];
    hits += a.is_hit();
    bool ok = a.is_hit() == b.is_hit();
    if (ok && a.is_hit()) {
      ok = close_t(a.t, b.t);
      // Different triangles only in a tie (the same t); the same triangle
      // must give the same barycentrics.
      if (ok && a.prim == b.prim) {
        ok = std::fabs(a.u - b.u) <= 1e-4f && std::fabs(a.v - b.v) <= 1e-4f;
      }
    }
    if (ok && !a.is_hit()) {
      ok = std::isinf(b.t) && b.t > 0 && b.u == 0.0f && b.v == 0.0f;
    }
    if (!ok && ++bad <= 5) {
      std::cerr << "ray " << i << ": " << ref_file << " (t=" << a.t << " prim=" << a.prim
                << " u=" << a.u << " v=" << a.v << ") vs " << other_file << " (t=" << b.t
                << " prim=" << b.prim << " u=" << b.u << " v=" << b.v << ")\n";
    }
  }
  if (bad != 0) return fail(std::to_string(bad) + " of " + std::to_string(ref.size()) + " differ");
  if (hits == 0) return fail(ref_file + " has no hit at all: a useless comparison");
  return 0;
}

int same_hits(const std::string& a_file, const std::string& b_file) {
  const std::vector<rtaccel::Hit> a = rtaccel::io::read_hits(a_file);
  const std::vector<rtaccel::Hit> b = rtaccel::io::read_hits(b_file);
  if (a.size() != b.size()) return fail("different counts");
  if (a.empty()) return 0;
  if (std::memcmp(a.data(), b.data(), a.size() * sizeof(rtaccel::Hit)) != 0) {
    return fail(a_file + " and " + b_file + " differ");
  }
  return 0;
}

bool read_single_line(const std::string& file, std::string& line) {
  std::ifstream in(file);
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  if (text.empty() || text.back() != '\n') return false;
  line = text.substr(0, text.size() - 1);
  return line.find('\n') == std::string::npos;
}

// Reads a file that must hold exactly one line of JSON; 0 on success.
int parse_json_line(const std::string& file, nlohmann::json& j) {
  std::string line;
  if (!read_single_line(file, line)) return fail(file + ": not exactly one line");
  try {
    j = nlohmann::json::parse(line);
  } catch (const std::exception& e) {
    return fail(file + ": not JSON: " + e.what());
  }
  return 0;
}

int trace_json(const std::string& file, std::uint64_t rays, const std::string& query,
               std::size_t repeat) {
  nlohmann::json j;
  if (const int failed = parse_json_line(file, j)) return failed;
  for (const char* key : {"accel", "mesh", "triangles", "rays", "query", "threads", "build_ms",
                          "trace_ms_median", "trace_ms", "mrays_per_s", "hits"}) {
    if (!j.contains(key)) return fail(file + ": no key " + key);
  }
  if (!j["accel"].is_string() || !j["mesh"].is_string()) return fail("accel/mesh not strings");
  if (j["rays"] != rays) return fail("rays is " + j["rays"].dump());
  if (j["query"] != query) return fail("query is " + j["query"].dump());
  if (!j["trace_ms"].is_array() || j["trace_ms"].size() != repeat) {
    return fail("trace_ms is " + j["trace_ms"].dump());
  }
  std::vector<double> times = j["trace_ms"].get<std::vector<double>>();
  std::sort(times.begin(), times.end());
  const double median = j["trace_ms_median"].get<double>();
  if (median < times.front() || median > times.back()) return fail("median outside the times");
  if (!(j["build_ms"].get<double>() >= 0.0)) return fail("bad build_ms");
  if (!(j["mrays_per_s"].get<double>() > 0.0)) return fail("mrays_per_s not positive");
  if (!(j["threads"].get<int>() >= 1)) return fail("threads < 1");
  if (!(j["triangles"].get<std::uint64_t>() >= 1)) return fail("no triangles");
  if (j["hits"].get<std::uint64_t>() > rays) return fail("more hits than rays");
  return 0;
}

int info_json(const std::string& file, std::uint64_t triangles) {
  nlohmann::json j;
  if (const int failed = parse_json_line(file, j)) return failed;
  if (j["triangles"] != triangles) return fail("triangles is " + j["triangles"].dump());
  if (j["vertices"] != 3 * triangles) return fail("vertices is " + j["vertices"].dump());
  if (j["valid_triangles"] != triangles) return fail("valid_triangles");
  if (j["flagged_triangles"]["total"] != 0) return fail("flagged");
  const nlohmann::json& box = j["bounds"];
  for (int axis = 0; axis < 3; ++axis) {
    if (!(box["min"][axis].get<double>() < box["max"][axis].get<double>())) return fail("bounds");
  }
  const nlohmann::json& s = j["stats"];
  for (const char* key : {"accel", "triangles", "valid_triangles", "nodes", "leaves", "max_depth",
                          "mean_leaf_triangles", "max_leaf_triangles", "node_bytes", "index_bytes",
                          "triangle_bytes", "total_bytes", "bytes_per_node", "bytes_per_triangle",
                          "sah_cost", "sah_traversal_cost", "sah_triangle_cost", "build_ms"}) {
    if (!s.contains(key)) return fail(std::string("stats has no key ") + key);
  }
  if (s["triangles"] != triangles) return fail("stats.triangles");
  if (s["total_bytes"].get<std::uint64_t>() != s["node_bytes"].get<std::uint64_t>() +
                                                   s["index_bytes"].get<std::uint64_t>() +
                                                   s["triangle_bytes"].get<std::uint64_t>()) {
    return fail("total_bytes is not the sum of its parts");
  }
  if (!(s["nodes"].get<std::uint64_t>() >= s["leaves"].get<std::uint64_t>())) return fail("nodes");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.size() == 3 && args[0] == "compare-hits") return compare_hits(args[1], args[2]);
    if (args.size() == 3 && args[0] == "same-hits") return same_hits(args[1], args[2]);
    if (args.size() == 5 && args[0] == "trace-json") {
      return trace_json(args[1], std::stoull(args[2]), args[3], std::stoull(args[4]));
    }
    if (args.size() == 3 && args[0] == "info-json") return info_json(args[1], std::stoull(args[2]));
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return fail("usage: cli_check compare-hits|same-hits|trace-json|info-json ...");
}
