// Helper for the CLI tests (cli_test.sh): checks files the CLI wrote.
//
//   cli_check compare-hits REF.hits OTHER.hits   closest hits agree (ties aside)
//   cli_check same-hits A.hits B.hits            records bitwise equal
//   cli_check trace-json FILE RAYS QUERY REPEAT  FILE is one JSON line of `rtaccel trace`
//   cli_check info-json FILE TRIANGLES           FILE is one JSON object of `rtaccel info --json`
//   cli_check hits-version FILE VERSION          FILE is a .hits file of that version
//   cli_check scene-hits SCENE.json RAYS HITS closest|any
//                                                HITS (version 2) holds naive's answers on the
//                                                scene's instances flattened into one mesh
//
// Exit 0 when the check passes, 1 (with the reason on stderr) when not.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/io/mesh_import.hpp"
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
  // A mesh's line names the mesh, a scene's the scene file.
  const char* source = j.contains("scene") ? "scene" : "mesh";
  for (const char* key : {"accel", source, "triangles", "rays", "query", "threads", "build_ms",
                          "trace_ms_median", "trace_ms", "mrays_per_s", "hits"}) {
    if (!j.contains(key)) return fail(file + ": no key " + key);
  }
  if (!j["accel"].is_string() || !j[source].is_string()) return fail("accel/mesh not strings");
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
                          "triangle_bytes", "mesh_copy_bytes", "total_bytes", "bytes_per_node", "bytes_per_triangle",
                          "sah_cost", "sah_traversal_cost", "sah_triangle_cost", "build_ms"}) {
    if (!s.contains(key)) return fail(std::string("stats has no key ") + key);
  }
  if (s["triangles"] != triangles) return fail("stats.triangles");
  if (s["total_bytes"].get<std::uint64_t>() != s["node_bytes"].get<std::uint64_t>() +
                                                   s["index_bytes"].get<std::uint64_t>() +
                                                   s["triangle_bytes"].get<std::uint64_t>() +
                                                   s["mesh_copy_bytes"].get<std::uint64_t>()) {
    return fail("total_bytes is not the sum of its parts");
  }
  if (!(s["nodes"].get<std::uint64_t>() >= s["leaves"].get<std::uint64_t>())) return fail("nodes");
  return 0;
}

int hits_version(const std::string& file, std::uint32_t version) {
  std::ifstream in(file, std::ios::binary);
  unsigned char header[16] = {};
  in.read(reinterpret_cast<char*>(header), 16);
  if (in.gcount() != 16) return fail(file + ": no 16-byte header");
  const std::uint32_t found = std::uint32_t{header[4]} | std::uint32_t{header[5]} << 8 |
                              std::uint32_t{header[6]} << 16 | std::uint32_t{header[7]} << 24;
  if (std::memcmp(header, "HITS", 4) != 0 || found != version)
    return fail(file + ": version " + std::to_string(found) + ", expected " + std::to_string(version));
  const std::size_t records = rtaccel::io::read_hits(file).size();
  const std::size_t expected = 16 + records * (version == 1 ? 16 : 24);
  std::ifstream sized(file, std::ios::binary | std::ios::ate);
  if (static_cast<std::size_t>(sized.tellg()) != expected) return fail(file + ": wrong size for its version");
  return 0;
}

// The scene file's instances with their transforms applied to the vertices
// here, one copy after another, read with nlohmann directly (not with the
// library's scene loader, which is what is under test). Each flattened
// triangle remembers its mesh, instance id and triangle index.
struct FlatScene {
  rtaccel::TriangleMesh mesh;
  std::vector<std::uint32_t> geom, inst, prim;
};

FlatScene flatten_scene(const std::string& file) {
  std::ifstream in(file);
  const nlohmann::json root = nlohmann::json::parse(in);
  const std::filesystem::path folder = std::filesystem::path(file).parent_path();
  std::vector<rtaccel::TriangleMesh> meshes;
  for (const auto& entry : root["meshes"]) {
    meshes.push_back(entry.contains("spec") ? rtaccel::gen::load_mesh(entry["spec"].get<std::string>())
                                            : rtaccel::io::import_mesh(folder / entry["file"].get<std::string>()));
  }
  FlatScene flat;
  const auto& instances = root["instances"];
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const auto& instance = instances[i];
    const auto mesh_index = instance["mesh"].get<std::uint32_t>();
    const rtaccel::TriangleMesh& mesh = meshes.at(mesh_index);
    std::vector<float> m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    if (instance.contains("transform")) m = instance["transform"].get<std::vector<float>>();
    const auto id = instance.contains("id") ? instance["id"].get<std::uint32_t>() : static_cast<std::uint32_t>(i);
    const auto base = static_cast<std::uint32_t>(flat.mesh.positions.size());
    for (const rtaccel::Vec3f& p : mesh.positions)
      flat.mesh.positions.push_back({m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                                     m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                                     m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]});
    for (std::size_t t = 0; t < mesh.indices.size(); ++t) {
      const auto& tri = mesh.indices[t];
      flat.mesh.indices.push_back({base + tri[0], base + tri[1], base + tri[2]});
      flat.geom.push_back(mesh_index);
      flat.inst.push_back(id);
      flat.prim.push_back(static_cast<std::uint32_t>(t));
    }
  }
  return flat;
}

int scene_hits(const std::string& scene_file, const std::string& rays_file, const std::string& hits_file,
               const std::string& query) {
  if (const int failed = hits_version(hits_file, 2)) return failed;
  const FlatScene flat = flatten_scene(scene_file);
  const std::vector<rtaccel::Ray> rays = rtaccel::io::read_rays(rays_file);
  const std::vector<rtaccel::Hit> hits = rtaccel::io::read_hits(hits_file);
  if (hits.size() != rays.size()) return fail(hits_file + ": not one record per ray");
  rtaccel::BuildOptions options;
  options.accel = "naive";
  const auto naive = rtaccel::make_accelerator(flat.mesh, options);
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::size_t bad = 0, found = 0;
  const auto report = [&](std::size_t i, const std::string& why) {
    if (++bad <= 5) std::cerr << "ray " << i << ": " << why << '\n';
  };
  if (query == "any") {
    std::vector<std::uint8_t> occluded(rays.size());
    naive->occluded(rays, occluded);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const rtaccel::Hit& h = hits[i];
      const bool zero = h.t == 0.0f && h.prim == 0 && h.u == 0.0f && h.v == 0.0f && h.geom == 0 && h.inst == 0;
      const bool miss = std::isinf(h.t) && h.t > 0 && h.prim == kNone && h.geom == kNone && h.inst == kNone;
      found += occluded[i] != 0;
      if (occluded[i] != 0 ? !zero : !miss) report(i, "occlusion record disagrees with naive");
    }
  } else {
    std::vector<rtaccel::Hit> expected(rays.size());
    naive->intersect(rays, expected);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const rtaccel::Hit& e = expected[i];
      const rtaccel::Hit& h = hits[i];
      if (!e.is_hit()) {
        const bool miss = std::isinf(h.t) && h.t > 0 && h.prim == kNone && h.geom == kNone && h.inst == kNone &&
                          h.u == 0.0f && h.v == 0.0f;
        if (!miss) report(i, "naive misses, the scene does not write a miss record");
        continue;
      }
      ++found;
      if (!h.is_hit() || !(std::fabs(h.t - e.t) <= 1e-5f * std::max(1.0f, std::fabs(e.t)))) {
        report(i, "t=" + std::to_string(h.t) + " prim=" + std::to_string(h.prim) + ", naive t=" + std::to_string(e.t));
        continue;
      }
      const bool same = h.prim == flat.prim[e.prim] && h.geom == flat.geom[e.prim] && h.inst == flat.inst[e.prim];
      // Another triangle only in a tie, at the same distance.
      if (same ? !(std::fabs(h.u - e.u) <= 1e-3f && std::fabs(h.v - e.v) <= 1e-3f) : h.t != e.t)
        report(i, "(prim, geom, inst) = (" + std::to_string(h.prim) + ", " + std::to_string(h.geom) + ", " +
                      std::to_string(h.inst) + "), naive's triangle is (" + std::to_string(flat.prim[e.prim]) + ", " +
                      std::to_string(flat.geom[e.prim]) + ", " + std::to_string(flat.inst[e.prim]) + ")");
    }
  }
  if (bad != 0) return fail(std::to_string(bad) + " of " + std::to_string(rays.size()) + " disagree with naive");
  if (found == 0) return fail("naive finds nothing: a useless comparison");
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
    if (args.size() == 3 && args[0] == "hits-version")
      return hits_version(args[1], static_cast<std::uint32_t>(std::stoul(args[2])));
    if (args.size() == 5 && args[0] == "scene-hits") return scene_hits(args[1], args[2], args[3], args[4]);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return fail("usage: cli_check compare-hits|same-hits|trace-json|info-json|hits-version|scene-hits ...");
}
