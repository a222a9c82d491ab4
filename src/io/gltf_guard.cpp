// glTF guard. Assimp 5.2 parses glTF's JSON recursively (deep nesting
// overflows the stack), allocates `count - 2` faces for triangle strips and
// fans and `count - 1` for line strips without checking count (a strip of one
// index asks for 2^64 - 1 faces; a fan of two writes past a zero-length
// array); its glTF 1.0 reader checks even less (it dereferences faces it has
// not filled in for strips and fans, and reads accessors past their data).
#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "detail/format_guards.hpp"
#include "detail/json_duplicate_keys.hpp"
#include "detail/text_scan.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::io::detail {
namespace {

namespace fs = std::filesystem;

constexpr int kGltfMaxNesting = 256;

// The JSON text of a .gltf file, or of a binary .glb container.
std::string_view gltf_json(const fs::path& file, std::string_view data) {
  if (data.size() < 4 || data.substr(0, 4) != "glTF") return data;
  if (data.size() < 20) throw IoError(file, "truncated binary glTF: no room for its header");
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(data[at + static_cast<std::size_t>(i)]);
    return v;
  };
  // Version 2: 12-byte header, then chunks (length, type, data), the JSON
  // chunk first. Version 1: 20-byte header ending in the content's length
  // and format (0 = JSON), then the content.
  const std::uint32_t version = u32(4);
  const std::uint64_t length = u32(12);
  const bool is_json = version == 2 ? u32(16) == 0x4E4F534Au : u32(16) == 0;
  if ((version != 1 && version != 2) || !is_json || length > data.size() - 20)
    throw IoError(file, "binary glTF: the header does not describe a JSON chunk inside the file");
  return data.substr(20, static_cast<std::size_t>(length));
}

// Deepest nesting of arrays and objects, counting outside strings only.
int json_nesting(std::string_view json) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > kGltfMaxNesting) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// glTF 2 refers by array index, glTF 1 by string id into an object.
const nlohmann::json* gltf_lookup(const nlohmann::json& root, const char* collection, const nlohmann::json& ref) {
  const auto it = root.find(collection);
  if (it == root.end()) return nullptr;
  if (it->is_array() && ref.is_number_unsigned() && ref.get<std::uint64_t>() < it->size())
    return &(*it)[static_cast<std::size_t>(ref.get<std::uint64_t>())];
  if (it->is_object() && ref.is_string()) {
    const auto found = it->find(ref.get<std::string>());
    if (found != it->end()) return &*found;
  }
  return nullptr;
}

// An accessor's "count" as Assimp reads it: an unsigned integer, else 0.
std::uint64_t gltf_accessor_count(const nlohmann::json* accessor) {
  if (accessor == nullptr || !accessor->is_object()) return 0;
  const auto count = accessor->find("count");
  return count != accessor->end() && count->is_number_unsigned() ? count->get<std::uint64_t>() : 0;
}

}  // namespace

void guard_gltf(const fs::path& file, std::string_view data) {
  const std::string_view json = gltf_json(file, data);
  if (json_nesting(json) > kGltfMaxNesting)
    throw IoError(file, "glTF JSON nested more than " + to_string(kGltfMaxNesting) +
                            " levels deep (Assimp 5.2 would overflow its stack)");
  // Assimp's JSON reader takes the first of two equal keys, this one the
  // last: refuse files where that could make a difference.
  detail::DuplicateKeyFinder keys;
  const nlohmann::json root = nlohmann::json::parse(json.begin(), json.end(), keys.callback(), false);
  if (root.is_discarded()) throw IoError(file, "glTF: not valid JSON");
  if (keys.found()) throw IoError(file, "glTF: a JSON object has the same key twice");
  if (!root.is_object()) throw IoError(file, "glTF: the JSON is not an object");

  bool version1 = false;
  if (const auto asset = root.find("asset"); asset != root.end() && asset->is_object()) {
    const auto version = asset->find("version");
    if (version != asset->end())
      version1 = version->is_string() ? version->get<std::string>().rfind('1', 0) == 0
                                      : (version->is_number() && version->get<double>() < 2.0);
  }

  // Assimp tries its glTF 1.0 reader first, and that one loads the whole
  // scene whenever "scene" names it by string id (glTF 1.0 style), whatever
  // the version says. It checks no accessor against its buffer view, and
  // Debian's build stops the process on the resulting assertion.
  const auto scene = root.find("scene");
  if (version1 || (scene != root.end() && scene->is_string()))
    throw IoError(file, "glTF 1.0 is not supported (Assimp 5.2's glTF 1.0 reader does not check its input); "
                        "convert the file to glTF 2.0");

  const auto meshes = root.find("meshes");
  if (meshes == root.end() || !(meshes->is_array() || meshes->is_object())) return;
  for (const auto& mesh : *meshes) {
    if (!mesh.is_object()) continue;
    const auto primitives = mesh.find("primitives");
    if (primitives == mesh.end() || !primitives->is_array()) continue;
    for (const auto& primitive : *primitives) {
      if (!primitive.is_object()) continue;
      const auto mode_field = primitive.find("mode");
      if (mode_field == primitive.end()) continue;  // triangles
      if (!mode_field->is_number_unsigned() || mode_field->get<std::uint64_t>() > 6)
        throw IoError(file, "glTF primitive mode is not one of 0 to 6");
      const auto mode = mode_field->get<std::uint64_t>();
      if (mode != 2 && mode != 3 && mode != 5 && mode != 6) continue;  // loops, line strips, strips, fans
      // The vertices the mode strings together: the index accessor's when
      // Assimp finds one, else the positions' (0 when it finds none).
      std::uint64_t vertices = 0;
      if (const auto attributes = primitive.find("attributes"); attributes != primitive.end() && attributes->is_object())
        if (const auto position = attributes->find("POSITION"); position != attributes->end())
          vertices = gltf_accessor_count(gltf_lookup(root, "accessors", *position));
      if (const auto indices = primitive.find("indices"); indices != primitive.end())
        if (const nlohmann::json* accessor = gltf_lookup(root, "accessors", *indices))
          vertices = std::min(vertices, gltf_accessor_count(accessor));
      const std::uint64_t minimum = (mode == 5 || mode == 6) ? 3 : 2;
      if (vertices < minimum)
        throw IoError(file, std::string("glTF primitive with ") +
                                (mode >= 5 ? "triangle strip or fan" : "line strip or loop") + " mode has " +
                                to_string(vertices) + " vertices, fewer than " + to_string(minimum));
    }
  }
}

}  // namespace rtaccel::io::detail
