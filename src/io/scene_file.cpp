// JSON scene files (docs/file-formats.md, "Scene files") and building a
// two-level Scene from a SceneDescription. The Assimp reader is in
// scene_import.cpp.
//
// The JSON reader checks the whole document (every key, type, index and
// transform) before it loads any mesh, so a mistake in the last instance is
// reported at once, not after a large mesh has been read.
#include "rtaccel/io/scene_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "detail/file_access.hpp"
#include "detail/json_duplicate_keys.hpp"
#include "detail/scene_checks.hpp"
#include "detail/text_scan.hpp"
#include "rtaccel/gen/scene_generators.hpp"
#include "rtaccel/gen/subdivided_mesh.hpp"
#include "rtaccel/io/mesh_import.hpp"

namespace rtaccel::io {

namespace detail {

std::optional<std::string> transform_problem(const Transform3x4& object_to_world) {
  const auto& m = object_to_world.m;
  for (const float element : m)
    if (!std::isfinite(element)) return "has a NaN or infinite element";
  double a[3][3];
  double largest = 0;
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 3; ++column) {
      a[row][column] = m[row * 4 + column];
      largest = std::max(largest, std::fabs(a[row][column]));
    }
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (!(largest > 0) || !(std::fabs(det) > 1e-12 * largest * largest * largest))
    return "is singular (it flattens space onto a plane, a line or a point)";
  // The inverse's linear part is the adjugate over det, its translation that
  // part applied to -t: all of it must fit floats, as the core stores it.
  double inverse[3][3];
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 3; ++column) {
      const int r0 = (column + 1) % 3, r1 = (column + 2) % 3, c0 = (row + 1) % 3, c1 = (row + 2) % 3;
      inverse[row][column] = (a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]) / det;
    }
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  for (int row = 0; row < 3; ++row) {
    double moved = 0;
    for (int column = 0; column < 3; ++column) {
      if (!(std::fabs(inverse[row][column]) <= kFloatMax)) return "has an inverse outside the float range";
      moved += inverse[row][column] * double(m[column * 4 + 3]);
    }
    if (!(std::fabs(moved) <= kFloatMax)) return "has an inverse outside the float range";
  }
  return std::nullopt;
}

}  // namespace detail

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using detail::printable;
using detail::to_string;

// A JSON value for a message: scalars as written (shortened), containers by kind.
std::string describe(const json& value) {
  if (value.is_object()) return "an object";
  if (value.is_array()) return "an array of " + to_string(value.size());
  if (value.is_null()) return "null";
  return printable(value.dump(), 40);
}

// Parses the text, refusing an object with the same key twice (which
// nlohmann would resolve silently, to the last one).
json parse_unique_keys(const fs::path& file, const std::string& text) {
  detail::DuplicateKeyFinder keys;
  json root;
  try {
    root = json::parse(text, keys.callback(), true);
  } catch (const json::parse_error& e) {
    std::string message = e.what();
    if (const std::size_t close = message.find("] "); message.rfind("[json.exception", 0) == 0 && close != std::string::npos)
      message.erase(0, close + 2);
    throw IoError(file, "not valid JSON: " + printable(message, 200));
  }
  if (keys.found()) throw IoError(file, "a JSON object has the key \"" + printable(keys.duplicate()) + "\" twice");
  return root;
}

void reject_unknown_keys(const fs::path& file, const std::string& where, const json& object,
                         std::initializer_list<const char*> known) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (std::any_of(known.begin(), known.end(), [&](const char* k) { return it.key() == k; })) continue;
    std::string list;
    for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + "\"" + k + "\"";
    throw IoError(file, where + ": unknown key \"" + printable(it.key()) + "\" (known: " + list + ")");
  }
}

// A JSON integer (not 1.0, not "1") in [0, max], or nullopt.
std::optional<std::uint64_t> json_uint(const json& value, std::uint64_t max) {
  if (value.is_number_unsigned()) {
    const auto v = value.get<std::uint64_t>();
    if (v <= max) return v;
  } else if (value.is_number_integer()) {
    const auto v = value.get<std::int64_t>();
    if (v >= 0 && static_cast<std::uint64_t>(v) <= max) return static_cast<std::uint64_t>(v);
  }
  return std::nullopt;
}

// What meshes[i] asks for, checked but not yet loaded.
struct MeshSource {
  bool is_file = false;
  std::string text;  // the path as written, or the spec
};

MeshSource parse_mesh(const fs::path& file, const json& entry, std::size_t index) {
  const std::string where = "meshes[" + to_string(index) + "]";
  if (!entry.is_object())
    throw IoError(file, where + ": expected an object with \"file\" or \"spec\", got " + describe(entry));
  reject_unknown_keys(file, where, entry, {"file", "spec"});
  const bool has_file = entry.contains("file"), has_spec = entry.contains("spec");
  if (has_file && has_spec) throw IoError(file, where + ": has both \"file\" and \"spec\"; give one");
  if (!has_file && !has_spec)
    throw IoError(file, where + ": needs \"file\" (a mesh file) or \"spec\" (a generated mesh)");
  MeshSource source;
  source.is_file = has_file;
  const char* key = has_file ? "file" : "spec";
  const json& value = entry[key];
  if (!value.is_string()) throw IoError(file, where + "." + key + ": expected a string, got " + describe(value));
  source.text = value.get<std::string>();
  if (source.text.empty()) throw IoError(file, where + "." + key + ": empty string");
  if (!has_file && !gen::is_scene_spec(source.text))
    throw IoError(file, where + ".spec: \"" + printable(source.text) +
                            "\" is not a generated-mesh spec (uniform:N[:SEED], clustered:N[:SEED], "
                            "sphere[:SUBDIVISIONS], subdivided:LEVELS:FILE); give a mesh file as \"file\"");
  return source;
}

// A path in the scene file, relative to the scene file's folder.
fs::path beside(const fs::path& scene_file, const std::string& path) {
  const fs::path p(path);
  return p.is_absolute() ? p : scene_file.parent_path() / p;
}

// The spec with the file of a subdivided:LEVELS:FILE spec (at any depth)
// made relative to the scene file's folder, as a "file" entry is.
std::string resolve_spec(const fs::path& scene_file, const std::string& spec) {
  if (!gen::is_subdivided_mesh_spec(spec)) return spec;
  const gen::SubdividedMeshSpec parsed = gen::parse_subdivided_mesh_spec(spec);
  const std::string inner = gen::is_scene_spec(parsed.file) ? resolve_spec(scene_file, parsed.file)
                                                            : beside(scene_file, parsed.file).string();
  return "subdivided:" + to_string(parsed.levels) + ":" + inner;
}

TriangleMesh load_mesh_source(const fs::path& file, const MeshSource& source, std::size_t index) {
  const std::string where = "meshes[" + to_string(index) + "]." + (source.is_file ? "file" : "spec");
  try {
    if (source.is_file) return import_mesh(beside(file, source.text));
    return gen::load_mesh(resolve_spec(file, source.text));
  } catch (const IoError& e) {
    throw IoError(file, where + ": " + e.what());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    // A malformed spec, or a generated mesh that is too large.
    throw IoError(file, where + ": " + e.what());
  }
}

Transform3x4 parse_transform(const fs::path& file, const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 12)
    throw IoError(file, where + ": expected an array of 12 numbers (a row-major 3x4 matrix), got " + describe(value));
  Transform3x4 transform;
  for (std::size_t k = 0; k < 12; ++k) {
    const json& element = value[k];
    const std::string at = where + "[" + to_string(k) + "]";
    if (!element.is_number()) throw IoError(file, at + ": expected a number, got " + describe(element));
    const double d = element.get<double>();
    const auto f = static_cast<float>(d);
    if (!std::isfinite(d) || !std::isfinite(f))
      throw IoError(file, at + ": " + describe(element) + " is outside the float range");
    transform.m[k] = f;
  }
  if (const auto problem = detail::transform_problem(transform)) throw IoError(file, where + ": " + *problem);
  return transform;
}

SceneInstance parse_instance(const fs::path& file, const json& entry, std::size_t index, std::size_t mesh_count) {
  const std::string where = "instances[" + to_string(index) + "]";
  if (!entry.is_object()) throw IoError(file, where + ": expected an object, got " + describe(entry));
  reject_unknown_keys(file, where, entry, {"mesh", "transform", "id", "mask"});
  SceneInstance instance;
  const auto mesh = entry.find("mesh");
  if (mesh == entry.end()) throw IoError(file, where + ": no \"mesh\" (the index of an entry of \"meshes\")");
  const auto mesh_index = json_uint(*mesh, std::numeric_limits<std::uint32_t>::max());
  if (!mesh_index)
    throw IoError(file, where + ".mesh: expected a mesh index (an integer from 0), got " + describe(*mesh));
  if (*mesh_index >= mesh_count)
    throw IoError(file, where + ".mesh: " + to_string(*mesh_index) + " is out of range: the file has " +
                            to_string(mesh_count) + (mesh_count == 1 ? " mesh" : " meshes"));
  instance.mesh = static_cast<std::uint32_t>(*mesh_index);
  if (const auto transform = entry.find("transform"); transform != entry.end())
    instance.object_to_world = parse_transform(file, *transform, where + ".transform");
  // 0xFFFFFFFF is the id of no instance (Hit::inst of a miss).
  instance.id = static_cast<std::uint32_t>(index);
  if (const auto id = entry.find("id"); id != entry.end()) {
    const auto value = json_uint(*id, kInvalidId - 1);
    if (!value) throw IoError(file, where + ".id: expected an integer from 0 to 4294967294, got " + describe(*id));
    instance.id = static_cast<std::uint32_t>(*value);
  }
  if (const auto mask = entry.find("mask"); mask != entry.end()) {
    const auto value = json_uint(*mask, 0xFFFFFFFFu);
    if (!value)
      throw IoError(file, where + ".mask: expected an integer from 0 to 4294967295, got " + describe(*mask));
    instance.mask = static_cast<std::uint32_t>(*value);
  }
  return instance;
}

const json& top_level_array(const fs::path& file, const json& root, const char* key) {
  const auto it = root.find(key);
  if (it == root.end()) throw IoError(file, std::string("no \"") + key + "\" array");
  if (!it->is_array()) throw IoError(file, std::string("\"") + key + "\": expected an array, got " + describe(*it));
  return *it;
}

}  // namespace

SceneDescription read_scene_json(const fs::path& file) {
  std::ifstream in;
  const std::uint64_t size = detail::open_regular_file(file, in);
  if (size == 0) throw IoError(file, "empty file: expected a JSON scene");
  const json root = parse_unique_keys(file, detail::read_file_bytes(file, size));
  if (!root.is_object())
    throw IoError(file, "expected a JSON object {\"meshes\": [...], \"instances\": [...]}, got " + describe(root));
  reject_unknown_keys(file, "the top level", root, {"meshes", "instances"});
  const json& meshes = top_level_array(file, root, "meshes");
  const json& instances = top_level_array(file, root, "instances");
  // The top-level scene names instances by index, below kInvalidId.
  if (instances.size() >= kInvalidId) throw IoError(file, "too many instances: " + to_string(instances.size()));

  std::vector<MeshSource> sources;
  sources.reserve(meshes.size());
  for (std::size_t i = 0; i < meshes.size(); ++i) sources.push_back(parse_mesh(file, meshes[i], i));
  SceneDescription description;
  description.instances.reserve(instances.size());
  for (std::size_t i = 0; i < instances.size(); ++i)
    description.instances.push_back(parse_instance(file, instances[i], i, sources.size()));

  description.meshes.reserve(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) description.meshes.push_back(load_mesh_source(file, sources[i], i));
  return description;
}

SceneDescription load_scene_file(const fs::path& file) {
  if (detail::lowercase(file.extension().string()) == ".json") return read_scene_json(file);
  return import_scene(file);
}

// ---- building ---------------------------------------------------------------

namespace {

bool triangle_of(const SceneDescription& description, const Hit& hit, std::array<Vec3f, 3>& corners) {
  if (!hit.is_hit() || hit.inst >= description.instances.size()) return false;
  const SceneInstance& instance = description.instances[hit.inst];
  if (instance.mesh >= description.meshes.size()) return false;
  std::array<Vec3f, 3> object;
  if (!gen::mesh_triangle(description.meshes[instance.mesh], hit, object)) return false;
  for (int k = 0; k < 3; ++k) corners[k] = instance.object_to_world.point(object[k]);
  return true;
}

}  // namespace

SceneStats BuiltScene::stats() const {
  SceneStats total = scene->stats();
  for (const auto& bottom : mesh_scenes) {
    if (!bottom) continue;
    const SceneStats s = bottom->stats();
    total.meshes += s.meshes;
    total.triangles += s.triangles;
    total.builds += s.builds;
    total.bytes += s.bytes;
    total.commit_ms += s.commit_ms;
  }
  return total;
}

Hit BuiltScene::to_file_hit(const Hit& scene_hit) const {
  if (!scene_hit.is_hit() || scene_hit.inst >= description->instances.size()) return scene_hit;
  const SceneInstance& instance = description->instances[scene_hit.inst];
  Hit hit = scene_hit;
  hit.geom = instance.mesh;
  hit.inst = instance.id;
  return hit;
}

void BuiltScene::to_file_hits(std::span<Hit> hits) const {
  for (Hit& hit : hits) hit = to_file_hit(hit);
}

bool BuiltScene::world_triangle(const Hit& scene_hit, std::array<Vec3f, 3>& corners) const {
  return triangle_of(*description, scene_hit, corners);
}

gen::TraceTarget BuiltScene::trace_target() const {
  gen::TraceTarget target;
  target.bounds = scene->bounds();
  target.intersect = [scene = scene](std::span<const Ray> rays, std::span<Hit> hits) { scene->intersect(rays, hits); };
  target.triangle = [description = description](const Hit& hit, std::array<Vec3f, 3>& corners) {
    return triangle_of(*description, hit, corners);
  };
  return target;
}

BuiltScene build_scene(SceneDescription description, const SceneOptions& options) {
  const std::size_t mesh_count = description.meshes.size();
  if (description.instances.size() >= kInvalidId)
    throw SceneError("scene description: too many instances (" + std::to_string(description.instances.size()) + ")");
  std::vector<bool> instanced(mesh_count, false);
  for (std::size_t i = 0; i < description.instances.size(); ++i) {
    const std::uint32_t mesh = description.instances[i].mesh;
    if (mesh >= mesh_count)
      throw SceneError("scene description: instance " + std::to_string(i) + " names mesh " + std::to_string(mesh) +
                       " of " + std::to_string(mesh_count));
    instanced[mesh] = true;
  }

  BuiltScene built;
  const auto shared = std::make_shared<const SceneDescription>(std::move(description));
  built.description = shared;
  built.mesh_scenes.resize(mesh_count);
  for (std::size_t m = 0; m < mesh_count; ++m) {
    const TriangleMesh& mesh = shared->meshes[m];
    if (!instanced[m] || mesh.count_valid() == 0) continue;
    MeshView view;
    view.vertices = &mesh.positions.data()->x;
    view.vertex_count = mesh.positions.size();
    view.indices = mesh.indices.data()->data();
    view.triangle_count = mesh.indices.size();
    auto bottom = std::make_shared<Scene>(options);
    bottom->add_mesh(view);
    bottom->commit();
    built.mesh_scenes[m] = std::move(bottom);
  }

  auto top = std::make_shared<Scene>(options);
  for (std::size_t i = 0; i < shared->instances.size(); ++i) {
    const SceneInstance& instance = shared->instances[i];
    if (!built.mesh_scenes[instance.mesh]) continue;
    try {
      top->add_instance(built.mesh_scenes[instance.mesh], instance.object_to_world, instance.mask,
                        static_cast<std::uint32_t>(i));
    } catch (const SceneError& e) {
      throw SceneError("scene description: instance " + std::to_string(i) + " (of mesh " +
                       std::to_string(instance.mesh) + "): " + e.what());
    }
  }
  top->commit();
  built.scene = std::move(top);
  return built;
}

}  // namespace rtaccel::io
