// Mesh import through Assimp 5.2, and OBJ export. docs/mesh-import.md describes
// the behaviour; this comment explains the structure.
//
// import_mesh
//   1. checks the file itself (exists, regular, readable, not empty) and its
//      extension (one Assimp knows);
//   2. for PLY, OFF and glTF, reads the file into memory and checks its
//      structure (guard_ply / guard_off / guard_gltf) before Assimp sees it:
//      Assimp 5.2's readers for these formats allocate whatever a header
//      claims, trust list lengths and strip lengths, overflow a line buffer
//      or the stack, clamp or drop bad faces silently, or misread some valid
//      files. The guards reject the inputs that would crash, hang, allocate
//      out of proportion or be misread; PLY and OFF are then parsed by Assimp
//      from the checked buffer (for PLY, one it reads correctly);
//   3. imports with no post-processing, rejects scenes whose meshes are not
//      structurally sound, then runs aiProcess_ValidateDataStructure before
//      any index is used;
//   4. concatenates the meshes in Assimp's order, fan-triangulating each
//      polygon (v0,v1,v2), (v0,v2,v3), ... and checking every index itself.
//
// write_obj writes coordinates in a form that both a correctly rounding
// parser and Assimp's own (not correctly rounding) float parser read back to
// the identical float, so write_obj -> import_mesh is bit-exact.
#include "rtaccel/io/mesh_import.hpp"

#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/importerdesc.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace rtaccel::io {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Small text helpers

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

bool iequals(std::string_view a, std::string_view b) { return a.size() == b.size() && lowercase(a) == lowercase(b); }

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Text from a file or from Assimp made safe for a one-line message.
std::string printable(std::string_view s, std::size_t max_len = 60) {
  std::string out;
  for (char c : s) {
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u == 0x7f) ? ' ' : c;
  }
  return out;
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

// A non-negative decimal integer, all digits; nullopt otherwise or above `max`.
std::optional<std::uint64_t> parse_uint(std::string_view s, std::uint64_t max) {
  if (s.empty()) return std::nullopt;
  std::uint64_t value = 0;
  for (char c : s) {
    if (!is_digit(c)) return std::nullopt;
    value = value * 10 + static_cast<std::uint64_t>(c - '0');
    if (value > max) return std::nullopt;
  }
  return value;
}

std::string to_string(std::uint64_t v) { return std::to_string(v); }

// ---------------------------------------------------------------------------
// The file itself

// Checks that `file` is an existing, readable, non-empty regular file and
// returns its size.
std::uint64_t check_input_file(const fs::path& file) {
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (ec || !fs::exists(status)) {
    if (ec && ec != std::errc::no_such_file_or_directory)
      throw IoError(file, "cannot open for reading: " + ec.message());
    throw IoError(file, "cannot open for reading: no such file");
  }
  if (fs::is_directory(status)) throw IoError(file, "cannot read: it is a directory, not a file");
  if (!fs::is_regular_file(status)) throw IoError(file, "cannot read: not a regular file");

  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw IoError(file, "cannot open for reading: " +
                            (err ? std::generic_category().message(err) : std::string("open failed")));
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (!in || size < 0) throw IoError(file, "cannot determine the file size");
  if (size == 0) throw IoError(file, "empty file: no mesh to import");
  return static_cast<std::uint64_t>(size);
}

std::string read_file_bytes(const fs::path& file, std::uint64_t size) {
  if (size > std::string().max_size()) throw IoError(file, "too large to read into memory");
  std::string data(static_cast<std::size_t>(size), '\0');
  std::ifstream in(file, std::ios::binary);
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (!in || static_cast<std::uint64_t>(in.gcount()) != size)
    throw IoError(file, "read error (did the file change while reading?)");
  return data;
}

std::string read_file_head(const fs::path& file, std::size_t n) {
  std::string data(n, '\0');
  std::ifstream in(file, std::ios::binary);
  in.read(data.data(), static_cast<std::streamsize>(n));
  data.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return data;
}

// ---------------------------------------------------------------------------
// PLY guard

enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };
enum class PlyType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

struct PlyTypeName {
  std::string_view name;
  PlyType type;
};
// The names Assimp 5.2's PLY parser understands (the spec's and the sized aliases).
constexpr PlyTypeName kPlyTypeNames[] = {
    {"char", PlyType::int8},      {"int8", PlyType::int8},       {"uchar", PlyType::uint8},
    {"uint8", PlyType::uint8},    {"short", PlyType::int16},     {"int16", PlyType::int16},
    {"ushort", PlyType::uint16},  {"uint16", PlyType::uint16},   {"int", PlyType::int32},
    {"int32", PlyType::int32},    {"uint", PlyType::uint32},     {"uint32", PlyType::uint32},
    {"float", PlyType::float32},  {"float32", PlyType::float32}, {"double", PlyType::float64},
    {"float64", PlyType::float64}, {"double64", PlyType::float64},
};

std::optional<PlyType> ply_type(std::string_view name) {
  for (const PlyTypeName& t : kPlyTypeNames)
    if (t.name == name) return t.type;
  return std::nullopt;
}

std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::int8: case PlyType::uint8: return 1;
    case PlyType::int16: case PlyType::uint16: return 2;
    case PlyType::int32: case PlyType::uint32: case PlyType::float32: return 4;
    case PlyType::float64: return 8;
  }
  return 8;
}

bool ply_is_integer(PlyType t) { return t != PlyType::float32 && t != PlyType::float64; }
bool ply_is_signed(PlyType t) { return t == PlyType::int8 || t == PlyType::int16 || t == PlyType::int32; }

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::uint8;  // lists only
  PlyType value_type = PlyType::float32;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  // Face elements: the properties Assimp's face loader reads (-1: none).
  int vertex_indices = -1;
  int texcoords = -1;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;     // offset of the first body byte
};

PlyHeader parse_ply_header(const fs::path& file, std::string_view data) {
  PlyHeader header;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  std::string_view line;
  auto next_line = [&]() {
    if (pos >= data.size()) return false;
    const std::size_t nl = data.find('\n', pos);
    const std::size_t stop = nl == std::string_view::npos ? data.size() : nl;
    line = data.substr(pos, stop - pos);
    pos = nl == std::string_view::npos ? data.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no;
    return true;
  };
  auto fail = [&](const std::string& what) {
    throw IoError(file, "PLY header line " + to_string(line_no) + ": " + what);
  };

  if (!next_line() || !iequals(line, "ply"))
    throw IoError(file, "not a PLY file: it does not start with a \"ply\" line");
  if (!next_line()) throw IoError(file, "truncated PLY header: no format line");
  {
    const auto words = split_words(line);
    if (words.size() != 3 || words[0] != "format")
      fail("expected \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
    if (words[1] == "ascii") header.format = PlyFormat::ascii;
    else if (words[1] == "binary_little_endian") header.format = PlyFormat::binary_little_endian;
    else if (words[1] == "binary_big_endian") header.format = PlyFormat::binary_big_endian;
    else fail("unknown format \"" + printable(words[1]) + "\"");
  }

  bool seen_vertex = false, seen_face = false;
  for (;;) {
    if (!next_line()) throw IoError(file, "truncated PLY header: no end_header line");
    // Assimp's line reader also ends lines at NUL, CR and form feed, and a
    // lone one of those can make it scan past its buffer.
    for (char c : line)
      if (c == '\0' || c == '\r' || c == '\f') fail("contains a NUL, carriage return or form feed character");
    const auto words = split_words(line);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];

    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      if (words.size() != 1) fail("unexpected text after end_header");
      header.body_offset = pos;
      break;
    }
    if (keyword == "element") {
      if (words.size() != 3) fail("expected \"element <name> <count>\"");
      const auto count = parse_uint(words[2], 0xFFFFFFFFu);
      if (!count) fail("element count \"" + printable(words[2]) + "\" is not an integer below 2^32");
      PlyElement element;
      element.name = std::string(words[1]);
      element.count = *count;
      // Assimp's loader assumes one vertex and one face element: a second one
      // writes past the arrays sized by the first.
      if (element.name == "vertex") {
        if (seen_vertex) fail("a second \"vertex\" element is not supported");
        seen_vertex = true;
      } else if (element.name == "face") {
        if (seen_face) fail("a second \"face\" element is not supported");
        seen_face = true;
      } else if (element.name == "tristrips") {
        fail("\"tristrips\" elements are not supported (Assimp 5.2 keeps one triangle per strip)");
      } else if (element.name == "TextureFile") {
        fail("an element named \"TextureFile\" is not supported");
      }
      header.elements.push_back(std::move(element));
      continue;
    }
    if (keyword == "property") {
      if (header.elements.empty()) fail("property before any element");
      PlyProperty property;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5) fail("expected \"property list <count type> <value type> <name>\"");
        const auto count_type = ply_type(words[2]);
        const auto value_type = ply_type(words[3]);
        if (!count_type) fail("unknown list count type \"" + printable(words[2]) + "\"");
        if (!value_type) fail("unknown property type \"" + printable(words[3]) + "\"");
        if (!ply_is_integer(*count_type)) fail("list count type \"" + printable(words[2]) + "\" is not an integer type");
        property.is_list = true;
        property.count_type = *count_type;
        property.value_type = *value_type;
        property.name = std::string(words[4]);
      } else {
        if (words.size() != 3) fail("expected \"property <type> <name>\"");
        const auto type = ply_type(words[1]);
        if (!type) fail("unknown property type \"" + printable(words[1]) + "\"");
        property.value_type = *type;
        property.name = std::string(words[2]);
      }
      PlyElement& element = header.elements.back();
      const int index = static_cast<int>(element.properties.size());
      if (element.name == "face" && property.is_list) {
        // The last matching list property wins, as in Assimp's face loader.
        if (property.name == "vertex_indices" || property.name == "vertex_index") element.vertex_indices = index;
        if (property.name == "texcoord") element.texcoords = index;
      }
      element.properties.push_back(std::move(property));
      continue;
    }
    fail("unexpected line \"" + printable(line) + "\"");
  }

  for (const PlyElement& element : header.elements)
    if (element.properties.empty() && element.count > 0)
      throw IoError(file, "PLY element \"" + printable(element.name) + "\" has " + to_string(element.count) +
                              " entries but no properties");
  return header;
}

// Assimp's face loader reads texture coordinate pairs for 6 to 8 coordinates
// and indexes the face's vertex list with them, without checking its length.
void check_face_texcoords(const fs::path& file, const PlyElement& element, std::uint64_t entry,
                          std::uint64_t index_count, std::uint64_t texcoord_count) {
  if (texcoord_count / 3 == 2 && index_count < (texcoord_count + 1) / 2)
    throw IoError(file, "PLY face " + to_string(entry) + " has " + to_string(texcoord_count) +
                            " texture coordinates but only " + to_string(index_count) +
                            " vertex indices (element \"" + printable(element.name) + "\")");
}

std::uint64_t load_ply_uint(const unsigned char* p, PlyType type, bool big_endian, bool& negative) {
  const std::size_t n = ply_size(type);
  std::uint64_t raw = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t byte = big_endian ? i : n - 1 - i;
    raw = raw << 8 | p[byte];
  }
  negative = ply_is_signed(type) && (raw >> (8 * n - 1)) != 0;
  return raw;
}

void check_ply_body_binary(const fs::path& file, std::string_view data, const PlyHeader& header) {
  const bool big_endian = header.format == PlyFormat::binary_big_endian;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  std::size_t pos = header.body_offset;
  const std::size_t size = data.size();

  for (const PlyElement& element : header.elements) {
    auto truncated = [&](std::uint64_t entry) {
      throw IoError(file, "truncated binary PLY: the data ends inside \"" + printable(element.name) + "\" entry " +
                              to_string(entry) + " of " + to_string(element.count) + " (the file has " +
                              to_string(size) + " bytes)");
    };
    const bool has_list = std::any_of(element.properties.begin(), element.properties.end(),
                                      [](const PlyProperty& p) { return p.is_list; });
    if (!has_list) {
      std::uint64_t entry_size = 0;
      for (const PlyProperty& p : element.properties) entry_size += ply_size(p.value_type);
      const std::uint64_t need = element.count * entry_size;  // < 2^32 * 2^40: no overflow
      if (need > size - pos) truncated((size - pos) / entry_size);
      pos += static_cast<std::size_t>(need);
      continue;
    }
    for (std::uint64_t entry = 0; entry < element.count; ++entry) {
      std::uint64_t index_count = 0, texcoord_count = 0;
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& p = element.properties[k];
        if (!p.is_list) {
          if (ply_size(p.value_type) > size - pos) truncated(entry);
          pos += ply_size(p.value_type);
          continue;
        }
        if (ply_size(p.count_type) > size - pos) truncated(entry);
        bool negative = false;
        const std::uint64_t n = load_ply_uint(bytes + pos, p.count_type, big_endian, negative);
        if (negative)
          throw IoError(file, "PLY \"" + printable(element.name) + "\" entry " + to_string(entry) + ": list \"" +
                                  printable(p.name) + "\" has a negative length");
        pos += ply_size(p.count_type);
        if (n > (size - pos) / ply_size(p.value_type)) truncated(entry);
        pos += static_cast<std::size_t>(n * ply_size(p.value_type));
        if (static_cast<int>(k) == element.vertex_indices) index_count = n;
        if (static_cast<int>(k) == element.texcoords) texcoord_count = n;
      }
      if (element.texcoords >= 0) check_face_texcoords(file, element, entry, index_count, texcoord_count);
    }
  }
}

// ASCII body: one line per entry, holding exactly the entry's values.
void check_ply_body_ascii(const fs::path& file, std::string_view data, const PlyHeader& header) {
  std::size_t pos = header.body_offset;
  std::size_t line_no = 0;
  std::string_view line;
  auto next_line = [&]() {
    if (pos >= data.size()) return false;
    const std::size_t nl = data.find('\n', pos);
    const std::size_t stop = nl == std::string_view::npos ? data.size() : nl;
    line = data.substr(pos, stop - pos);
    pos = nl == std::string_view::npos ? data.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no;
    return true;
  };
  auto where = [&]() { return "PLY body line " + to_string(line_no) + ": "; };

  for (const PlyElement& element : header.elements) {
    for (std::uint64_t entry = 0; entry < element.count; ++entry) {
      if (!next_line())
        throw IoError(file, "truncated PLY: the header declares " + to_string(element.count) + " \"" +
                                printable(element.name) + "\" entries but the file ends after " + to_string(entry));
      for (char c : line)
        if (c == '\0' || c == '\r' || c == '\f')
          throw IoError(file, where() + "contains a NUL, carriage return or form feed character");
      const auto words = split_words(line);
      if (words.empty())
        throw IoError(file, where() + "blank line where \"" + printable(element.name) + "\" entry " +
                                to_string(entry) + " should be (Assimp 5.2 misreads blank lines)");
      std::size_t w = 0;
      std::uint64_t index_count = 0, texcoord_count = 0;
      auto need_word = [&](const PlyProperty& p) {
        if (w >= words.size())
          throw IoError(file, where() + "too few values for \"" + printable(element.name) + "\" entry " +
                                  to_string(entry) + " (property \"" + printable(p.name) + "\")");
        return words[w++];
      };
      // Assimp reads integers with a parser that stops at the first non-digit
      // and wraps on overflow, so anything but a plain 32-bit integer would be
      // misread silently.
      auto check_integer = [&](std::string_view word, PlyType type) {
        std::string_view digits = word;
        bool minus = false;
        if (ply_is_signed(type) && !digits.empty() && (digits[0] == '-' || digits[0] == '+')) {
          minus = digits[0] == '-';
          digits.remove_prefix(1);
        }
        const std::uint64_t limit = ply_is_signed(type) ? (minus ? 0x80000000u : 0x7FFFFFFFu) : 0xFFFFFFFFu;
        if (!parse_uint(digits, limit))
          throw IoError(file, where() + "\"" + printable(word) + "\" is not a valid " +
                                  (ply_is_signed(type) ? "signed" : "unsigned") + " 32-bit integer");
      };
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& p = element.properties[k];
        if (!p.is_list) {
          const std::string_view word = need_word(p);
          if (ply_is_integer(p.value_type)) check_integer(word, p.value_type);
          continue;
        }
        const std::string_view count_word = need_word(p);
        const auto n = parse_uint(count_word, 0xFFFFFFFFu);
        if (!n)
          throw IoError(file, where() + "list length \"" + printable(count_word) + "\" of \"" + printable(p.name) +
                                  "\" is not a non-negative integer");
        if (*n > words.size() - w)
          throw IoError(file, where() + "list \"" + printable(p.name) + "\" claims " + to_string(*n) +
                                  " values but the line has only " + to_string(words.size() - w) + " more");
        for (std::uint64_t i = 0; i < *n; ++i) {
          const std::string_view word = words[w++];
          if (ply_is_integer(p.value_type)) check_integer(word, p.value_type);
        }
        if (static_cast<int>(k) == element.vertex_indices) index_count = *n;
        if (static_cast<int>(k) == element.texcoords) texcoord_count = *n;
      }
      if (w != words.size())
        throw IoError(file, where() + "has " + to_string(words.size()) + " values, more than \"" +
                                printable(element.name) + "\" entry " + to_string(entry) + " holds");
      if (element.texcoords >= 0) check_face_texcoords(file, element, entry, index_count, texcoord_count);
    }
  }
  // What follows the last entry is never parsed, but Assimp's line reader
  // still looks at it.
  for (std::size_t i = pos; i < data.size(); ++i) {
    const char c = data[i];
    if (c == '\0' || c == '\f' || (c == '\r' && (i + 1 == data.size() || data[i + 1] != '\n')))
      throw IoError(file, "PLY: a NUL, lone carriage return or form feed follows the last entry");
  }
}

const char* ply_type_name(PlyType t) {
  switch (t) {
    case PlyType::int8: return "char";
    case PlyType::uint8: return "uchar";
    case PlyType::int16: return "short";
    case PlyType::uint16: return "ushort";
    case PlyType::int32: return "int";
    case PlyType::uint32: return "uint";
    case PlyType::float32: return "float";
    case PlyType::float64: return "double";
  }
  return "double";
}

// The header as Assimp 5.2 reads it correctly. Its header parser re-reads a
// stale line buffer after skipping a comment (which can conjure up elements
// from an earlier line's text), drops properties that follow a comment or a
// blank line, and reads the count of an element with a name it does not know
// as 0 (so the next element's reader starts on that element's data). So: no
// comments, blank lines or odd spacing, canonical type names, and elements
// Assimp ignores renamed to "edge", one it parses and then ignores. For
// binary files the header ends in CR LF, or Assimp drops a first body byte of
// 0x0A, taking it for the rest of a line break.
std::string canonical_ply_header(const PlyHeader& header) {
  std::string out = "ply\nformat ";
  out += header.format == PlyFormat::ascii                  ? "ascii"
         : header.format == PlyFormat::binary_little_endian ? "binary_little_endian"
                                                            : "binary_big_endian";
  out += " 1.0\n";
  for (const PlyElement& element : header.elements) {
    const bool known = element.name == "vertex" || element.name == "face" || element.name == "material";
    out += "element " + (known ? element.name : std::string("edge")) + " " + to_string(element.count) + "\n";
    for (const PlyProperty& p : element.properties) {
      out += "property ";
      if (p.is_list) out += std::string("list ") + ply_type_name(p.count_type) + " ";
      out += std::string(ply_type_name(p.value_type)) + " " + p.name + "\n";
    }
  }
  out += header.format == PlyFormat::ascii ? "end_header\n" : "end_header\r\n";
  return out;
}

// Validates a PLY file and returns the bytes to hand to Assimp: the same
// elements and body under a header Assimp reads as intended.
std::string guard_ply(const fs::path& file, const std::string& data) {
  const PlyHeader header = parse_ply_header(file, data);
  if (header.format == PlyFormat::ascii)
    check_ply_body_ascii(file, data, header);
  else
    check_ply_body_binary(file, data, header);
  std::string out = canonical_ply_header(header);
  out.append(data, header.body_offset, std::string::npos);
  // Assimp's line reader mis-parses a last ASCII line that has no line break.
  if (header.format == PlyFormat::ascii && !out.empty() && out.back() != '\n') out += '\n';
  return out;
}

// ---------------------------------------------------------------------------
// OFF guard: walks the file with the same tokenizing rules as Assimp 5.2's
// OFF reader (which first reads the whole file as text, NUL-terminated).

bool off_line_end(char c) { return c == '\r' || c == '\n' || c == '\0' || c == '\f'; }

void off_skip_spaces_and_line_ends(const char*& p) {
  while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') ++p;
}

void off_skip_line(const char*& p) {
  while (*p != '\r' && *p != '\n' && *p != '\0') ++p;
  while (*p == '\r' || *p == '\n') ++p;
}

// Skips blanks, line breaks and comment lines (Assimp's NextToken).
void off_next_token(const char*& p, const char* end) {
  off_skip_spaces_and_line_ends(p);
  while (p < end && (*p == '#' || *p == '\n' || *p == '\r')) {
    off_skip_line(p);
    off_skip_spaces_and_line_ends(p);
  }
}

// Assimp reads each vertex and face line into a 4096-byte buffer and writes
// one byte past it for a line of 4096 characters or more.
constexpr std::size_t kOffMaxLine = 4095;

void guard_off(const fs::path& file, const std::string& data) {
  const std::size_t nul = data.find('\0');
  if (nul != std::string::npos)
    throw IoError(file, "OFF: byte " + to_string(nul) + " is NUL; OFF is a text format");
  std::string text = data;
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // Assimp drops a UTF-8 BOM
  text += '\0';
  const char* p = text.data();
  const char* const end = text.data() + text.size();

  off_next_token(p, end);
  const char* const keyword = p;
  bool has_dimension = false;
  if (p < end - 2 && p[0] == 'S' && p[1] == 'T') p += 2;
  if (p < end - 1 && p[0] == 'C') ++p;
  if (p < end - 1 && p[0] == 'N') ++p;
  if (p < end - 1 && p[0] == '4') ++p;
  if (p < end - 1 && p[0] == 'n') {
    has_dimension = true;
    ++p;
  }
  if (p < end - 3 && p[0] == 'O' && p[1] == 'F' && p[2] == 'F') {
    p += 3;
    off_next_token(p, end);
  } else {
    if (p != keyword) {
      // A header-less file whose vertex count starts with 4: Assimp takes
      // the 4 for the homogeneous-coordinates prefix of "4OFF".
      if (*keyword == '4')
        throw IoError(file, "OFF file without an OFF header line whose vertex count starts with 4: Assimp 5.2 "
                            "misreads it; add an \"OFF\" first line");
      throw IoError(file, "not an OFF file: it starts with neither an OFF header nor a vertex count");
    }
    off_next_token(p, end);
    if (p >= end - 1 || !is_digit(*p))
      throw IoError(file, "not an OFF file: it starts with neither an OFF header nor a vertex count");
  }
  if (has_dimension) {
    unsigned dimension = 0;
    while (is_digit(*p)) dimension = dimension * 10 + static_cast<unsigned>(*p++ - '0');
    off_next_token(p, end);
    if (dimension > 3) return;  // Assimp rejects it before allocating
  }
  off_next_token(p, end);

  // The counts line: vertices, faces and edges, on one line. Assimp does not
  // insist on that, and a missing edge count makes it take the first
  // coordinate for one and misread the vertices.
  std::uint64_t counts[3] = {0, 0, 0};
  static const char* const names[3] = {"vertex", "face", "edge"};
  for (int i = 0; i < 3; ++i) {
    if (i > 0)
      while (*p == ' ' || *p == '\t') ++p;
    if (!is_digit(*p))
      throw IoError(file, "OFF: the counts line must give vertex, face and edge counts (no " +
                              std::string(names[i]) + " count found)");
    const char* start = p;
    while (is_digit(*p)) ++p;
    const auto value = parse_uint(std::string_view(start, static_cast<std::size_t>(p - start)), 0xFFFFFFFFu);
    if (!value) throw IoError(file, "OFF: " + std::string(names[i]) + " count does not fit in 32 bits");
    if (!(*p == ' ' || *p == '\t' || off_line_end(*p) || *p == '#'))
      throw IoError(file, "OFF: malformed " + std::string(names[i]) + " count");
    counts[i] = *value;
  }
  off_next_token(p, end);
  const std::uint64_t vertices = counts[0], faces = counts[1];
  if (vertices == 0 || faces == 0) return;  // Assimp rejects these before allocating

  // Reads the next line the way Assimp's GetNextLine does: returns its text
  // and leaves p at the start of the following non-empty line.
  auto next_line = [&](std::string_view& line) {
    if (*p == '\0') return false;
    const char* start = p;
    while (!off_line_end(*p)) ++p;
    line = std::string_view(start, static_cast<std::size_t>(p - start));
    while (off_line_end(*p) && *p != '\0') ++p;
    if (line.size() > kOffMaxLine)
      throw IoError(file, "OFF: a line after the header is longer than " + to_string(kOffMaxLine) +
                              " characters (Assimp 5.2 cannot read it)");
    return true;
  };

  std::string_view line;
  for (std::uint64_t v = 0; v < vertices; ++v)
    if (!next_line(line))
      throw IoError(file, "truncated OFF: the header says " + to_string(vertices) + " vertices and " +
                              to_string(faces) + " faces but the file ends after " + to_string(v) + " vertices");

  for (std::uint64_t f = 0; f < faces; ++f) {
    if (!next_line(line))
      throw IoError(file, "truncated OFF: the header says " + to_string(faces) + " faces but the file ends after " +
                              to_string(f));
    std::size_t i = 0;
    auto skip_blanks = [&]() {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    };
    auto read_number = [&]() -> std::optional<std::uint64_t> {
      skip_blanks();
      const std::size_t start = i;
      while (i < line.size() && is_digit(line[i])) ++i;
      if (i == start || (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '#'))
        return std::nullopt;
      return parse_uint(line.substr(start, i - start), 0xFFFFFFFFFFull);
    };
    const std::string face = "OFF face " + to_string(f);
    const auto n = read_number();
    if (!n) throw IoError(file, face + ": the line does not start with a vertex count");
    if (*n == 0) throw IoError(file, face + " has no vertices (Assimp 5.2 would drop it)");
    if (*n > 9)
      throw IoError(file, face + " has " + to_string(*n) +
                              " vertices; Assimp 5.2's OFF reader drops faces with more than 9");
    for (std::uint64_t k = 0; k < *n; ++k) {
      const auto index = read_number();
      if (!index)
        throw IoError(file, face + " declares " + to_string(*n) + " vertices but lists only " + to_string(k) +
                                " valid vertex indices");
      if (*index >= vertices)
        throw IoError(file, face + " has vertex index " + to_string(*index) + " but the file has " +
                                to_string(vertices) + " vertices");
    }
  }
}

// ---------------------------------------------------------------------------
// glTF guard. Assimp 5.2 parses glTF's JSON recursively (deep nesting
// overflows the stack), allocates `count - 2` faces for triangle strips and
// fans and `count - 1` for line strips without checking count (a strip of one
// index asks for 2^64 - 1 faces; a fan of two writes past a zero-length
// array); its glTF 1.0 reader checks even less (it dereferences faces it has
// not filled in for strips and fans, and reads accessors past their data).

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

void guard_gltf(const fs::path& file, std::string_view data) {
  const std::string_view json = gltf_json(file, data);
  if (json_nesting(json) > kGltfMaxNesting)
    throw IoError(file, "glTF JSON nested more than " + to_string(kGltfMaxNesting) +
                            " levels deep (Assimp 5.2 would overflow its stack)");
  // Assimp's JSON reader takes the first of two equal keys, this one the
  // last: refuse files where that could make a difference.
  std::vector<std::vector<std::string>> keys;
  bool duplicate_key = false;
  const auto on_event = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys.emplace_back();
    } else if (event == Event::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == Event::key && !keys.empty() && parsed.is_string()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      auto& seen = keys.back();
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) duplicate_key = true;
      seen.push_back(key);
    }
    return true;
  };
  const nlohmann::json root = nlohmann::json::parse(json.begin(), json.end(), on_event, false);
  if (root.is_discarded()) throw IoError(file, "glTF: not valid JSON");
  if (duplicate_key) throw IoError(file, "glTF: a JSON object has the same key twice");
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

// ---------------------------------------------------------------------------
// Empty OBJ files

// True for an OBJ that states nothing but comments, blank lines and grouping
// or material statements: a deliberately empty file (write_obj writes one for
// an empty mesh), as opposed to some other file Assimp found no mesh in.
bool is_empty_obj(const fs::path& file, std::uint64_t size) {
  const std::string data = read_file_bytes(file, size);
  std::size_t pos = 0;
  while (pos < data.size()) {
    std::size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) nl = data.size();
    std::string_view line(data.data() + pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto words = split_words(line);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    if (keyword[0] == '#') continue;
    if (keyword == "o" || keyword == "g" || keyword == "s" || keyword == "mtllib" || keyword == "usemtl") continue;
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------
// Assimp

// Opens regular files only: a mesh that names a FIFO, a device or a
// directory (an OBJ's mtllib, a glTF buffer URI) cannot make the import hang.
class RegularFilesOnlyIOSystem : public Assimp::DefaultIOSystem {
 public:
  bool Exists(const char* path) const override { return is_regular_file_path(path); }

  Assimp::IOStream* Open(const char* path, const char* mode) override {
    if (mode == nullptr || mode[0] != 'r' || !is_regular_file_path(path)) return nullptr;
    return DefaultIOSystem::Open(path, mode);
  }

 private:
  static bool is_regular_file_path(const char* path) {
    if (path == nullptr) return false;
    std::error_code ec;
    return fs::is_regular_file(fs::path(path), ec);
  }
};

// Which importers claim an extension (lowercase, no dot).
int importers_claiming(const Assimp::Importer& importer, const std::string& extension) {
  int claimants = 0;
  for (std::size_t i = 0; i < importer.GetImporterCount(); ++i) {
    const aiImporterDesc* desc = importer.GetImporterInfo(i);
    if (desc == nullptr || desc->mFileExtensions == nullptr) continue;
    std::istringstream list(desc->mFileExtensions);
    std::string ext;
    while (list >> ext)
      if (lowercase(ext) == extension) {
        ++claimants;
        break;
      }
  }
  return claimants;
}

// Assimp's error text as one line, with the in-memory pseudo file name
// replaced by the real one.
std::string assimp_error(const fs::path& file, std::string message, const char* hint) {
  if (hint != nullptr) {
    const std::string pseudo = std::string("$$$___magic___$$$.") + hint;
    for (std::size_t at; (at = message.find(pseudo)) != std::string::npos;)
      message.replace(at, pseudo.size(), file.filename().string());
  }
  std::string out = printable(message, 300);
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out.empty() ? "unknown error" : out;
}

// Checks the pointers and counts that Assimp's own validation dereferences
// before checking them.
void check_scene_structure(const fs::path& file, const aiScene& scene) {
  if (scene.mNumMeshes > 0 && scene.mMeshes == nullptr) throw IoError(file, "Assimp returned a corrupt scene");
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh* mesh = scene.mMeshes[m];
    if (mesh == nullptr) throw IoError(file, "Assimp returned a corrupt scene (mesh " + to_string(m) + " missing)");
    if (mesh->mNumFaces > 0 && mesh->mFaces == nullptr)
      throw IoError(file, "Assimp returned a corrupt scene (mesh " + to_string(m) + " has no face array)");
    if (mesh->mNumVertices > 0 && mesh->mVertices == nullptr)
      throw IoError(file, "mesh " + to_string(m) + " has no vertex positions");
  }
}

TriangleMesh convert_scene(const fs::path& file, const aiScene& scene) {
  // Count first, so the limits are checked before anything is allocated.
  std::uint64_t vertex_total = 0, triangle_total = 0;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    vertex_total += mesh.mNumVertices;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices >= 3 && face.mIndices == nullptr)
        throw IoError(file, "face " + to_string(f) + " of mesh " + to_string(m) + " has no index array");
      if (face.mNumIndices >= 3) triangle_total += face.mNumIndices - 2;
    }
  }
  // Vertex indices are uint32; triangle indices must stay below kInvalidPrim.
  if (vertex_total > std::uint64_t{0xFFFFFFFF} + 1)
    throw IoError(file, "too many vertices for 32-bit indices: " + to_string(vertex_total));
  if (triangle_total >= kInvalidPrim)
    throw IoError(file, "too many triangles for 32-bit triangle indices: " + to_string(triangle_total));

  TriangleMesh out;
  out.positions.reserve(static_cast<std::size_t>(vertex_total));
  out.indices.reserve(static_cast<std::size_t>(triangle_total));
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      out.positions.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices < 3) continue;  // points and lines have no area
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= mesh.mNumVertices)
          throw IoError(file, "face " + to_string(f) + " of mesh " + to_string(m) + " has vertex index " +
                                  to_string(face.mIndices[k]) + " but the mesh has " + to_string(mesh.mNumVertices) +
                                  " vertices");
      const std::uint32_t v0 = base + face.mIndices[0];
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k)
        out.indices.push_back({v0, base + face.mIndices[k], base + face.mIndices[k + 1]});
    }
  }
  return out;
}

// ---------------------------------------------------------------------------
// OBJ output

// Assimp 5.2's float parser (fast_atoreal_move<float>), reproduced for the
// strings format_coordinate produces: it is not correctly rounded, so the
// writer checks what Assimp will read back.
std::optional<float> parse_like_assimp(std::string_view s) {
  static constexpr double kNegativePowers[16] = {0.0,   0.1,   0.01,  0.001, 1e-4,  1e-5,  1e-6,  1e-7,
                                                 1e-8,  1e-9,  1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15};
  std::size_t i = 0;
  auto digit_at = [&](std::size_t k) { return k < s.size() && is_digit(s[k]); };
  const bool negative = i < s.size() && s[i] == '-';
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  if (!(digit_at(i) || (i < s.size() && s[i] == '.' && digit_at(i + 1)))) return std::nullopt;

  float f = 0.0f;
  if (s[i] != '.') {
    std::uint64_t value = 0;
    while (digit_at(i)) {
      const std::uint64_t next = value * 10 + static_cast<std::uint64_t>(s[i] - '0');
      if (next / 10 != value) return std::nullopt;  // Assimp would overflow
      value = next;
      ++i;
    }
    f = static_cast<float>(value);
  }
  if (i < s.size() && s[i] == '.' && digit_at(i + 1)) {
    ++i;
    std::uint64_t value = 0;
    unsigned digits = 0;
    while (digit_at(i)) {
      value = value * 10 + static_cast<std::uint64_t>(s[i] - '0');
      ++i;
      if (++digits == 15) {
        while (digit_at(i)) ++i;
        break;
      }
    }
    double fraction = static_cast<double>(value);
    fraction *= kNegativePowers[digits];
    f += static_cast<float>(fraction);
  } else if (i < s.size() && s[i] == '.') {
    ++i;
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    const bool exponent_negative = i < s.size() && s[i] == '-';
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (!digit_at(i)) return std::nullopt;
    std::uint64_t value = 0;
    while (digit_at(i)) {
      value = value * 10 + static_cast<std::uint64_t>(s[i] - '0');
      if (value > 1000) return std::nullopt;
      ++i;
    }
    float exponent = static_cast<float>(value);
    if (exponent_negative) exponent = -exponent;
    f *= std::pow(10.0f, exponent);
  }
  if (i != s.size()) return std::nullopt;
  return negative ? -f : f;
}

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

// A form "<mantissa>e<exponent>" that Assimp's parser reads as exactly x, for
// magnitudes where no correctly rounded decimal does (below about 1e-8 or
// above about 1e18): Assimp scales the mantissa by powf(10, exponent) and
// rounds, so search the mantissas next to x / 10^exponent.
std::optional<std::string> assimp_exact_scientific(float x) {
  const float ax = std::fabs(x);
  if (!(ax > 0.0f) || !std::isfinite(ax)) return std::nullopt;
  const int e10 = static_cast<int>(std::floor(std::log10(static_cast<double>(ax))));
  for (int exponent = e10 - 18; exponent <= e10 + 1; ++exponent) {
    if (exponent < -45 || exponent > 38) continue;
    const float scale = std::pow(10.0f, static_cast<float>(exponent));
    if (!(scale > 0.0f) || !std::isfinite(scale)) continue;
    const double ideal = static_cast<double>(ax) / static_cast<double>(scale);
    if (ideal < 1e-7 || ideal > 9e18) continue;
    float m = std::nextafter(std::nextafter(std::nextafter(static_cast<float>(ideal), 0.0f), 0.0f), 0.0f);
    for (int step = 0; step < 7; ++step, m = std::nextafter(m, std::numeric_limits<float>::infinity())) {
      const float product = m * scale;
      if (!same_bits(product, ax)) continue;
      char buffer[64];
      const auto r = m == std::floor(m)
                         ? std::to_chars(buffer, buffer + sizeof buffer, static_cast<std::uint64_t>(m))
                         : std::to_chars(buffer, buffer + sizeof buffer, m, std::chars_format::fixed, 15);
      std::string text;
      if (x < 0) text += '-';
      text.append(buffer, r.ptr);
      text += 'e';
      text += std::to_string(exponent);
      const auto back = parse_like_assimp(text);
      if (back && same_bits(*back, x)) return text;
    }
  }
  return std::nullopt;
}

// True when both a correctly rounding parser and Assimp's read `text` as x.
bool reads_back_exactly(std::string_view text, float x) {
  float correct = 0.0f;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), correct);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !same_bits(correct, x)) return false;
  const auto assimp = parse_like_assimp(text);
  return assimp && same_bits(*assimp, x);
}

// The shortest text that reads back as exactly x under both parsers, trying
// the shortest round-trip form, then fixed and scientific forms with more
// digits. Where none qualifies (tiny and huge magnitudes), a form exact for
// Assimp alone; a correctly rounding parser then reads a neighbouring float.
std::string format_coordinate(float x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[64];
  auto text = [&](std::to_chars_result r) { return std::string_view(buffer, static_cast<std::size_t>(r.ptr - buffer)); };

  const std::string_view shortest = text(std::to_chars(buffer, buffer + sizeof buffer, x));
  if (reads_back_exactly(shortest, x)) return std::string(shortest);
  const std::string fallback(shortest);

  if (std::fabs(x) < 1e18f) {
    for (int precision = 0; precision <= 15; ++precision) {
      const std::string_view fixed = text(std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::fixed, precision));
      if (reads_back_exactly(fixed, x)) return std::string(fixed);
    }
  }
  for (int precision = 8; precision <= 16; ++precision) {
    const std::string_view sci =
        text(std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::scientific, precision));
    if (reads_back_exactly(sci, x)) return std::string(sci);
  }
  if (auto text_for_assimp = assimp_exact_scientific(x)) return *text_for_assimp;
  return fallback;
}

}  // namespace

TriangleMesh import_mesh(const std::filesystem::path& file) {
  const std::uint64_t size = check_input_file(file);

  Assimp::Importer importer;
  const std::string extension = lowercase(file.extension().string());
  if (extension.size() < 2)
    throw IoError(file, "no file extension: the mesh format is chosen by extension (.obj, .ply, .off, .stl, .gltf, "
                        ".glb, ...)");
  const std::string ext = extension.substr(1);
  if (!importer.IsExtensionSupported(extension))
    throw IoError(file, "unsupported file extension \"" + printable(extension) +
                            "\" (Assimp reads .obj, .ply, .off, .stl, .gltf, .glb, .fbx, .dae, .3ds and more)");

  // PLY and OFF are read from memory after their guard; for an extension
  // several importers claim (.gltf, .glb, .xml), Assimp falls back to content
  // sniffing, which could reach the PLY or OFF reader unguarded.
  std::string guarded;
  const char* hint = nullptr;
  if (ext == "ply") {
    guarded = guard_ply(file, read_file_bytes(file, size));
    hint = "ply";
  } else if (ext == "off") {
    guarded = read_file_bytes(file, size);
    guard_off(file, guarded);
    hint = "off";
  } else if (importers_claiming(importer, ext) > 1) {
    const std::string head = lowercase(read_file_head(file, 3));
    if (head == "ply" || head == "off")
      throw IoError(file, "the content looks like " + std::string(head == "ply" ? "PLY" : "OFF") +
                              " but the extension is " + printable(extension) + "; rename the file");
  }
  if (ext == "gltf" || ext == "glb") guard_gltf(file, read_file_bytes(file, size));

  importer.SetIOHandler(new RegularFilesOnlyIOSystem);  // the importer owns it
  // Formats with skeletons but no meshes would otherwise get made-up geometry.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);

  const aiScene* scene = nullptr;
  try {
    // No post-processing: no triangulation (fans are made below, in a known
    // order), no welding, no sorting. Validation comes after the checks below.
    scene = hint != nullptr ? importer.ReadFileFromMemory(guarded.data(), guarded.size(), 0, hint)
                            : importer.ReadFile(file.string(), 0);
    if (scene == nullptr)
      throw IoError(file, "Assimp cannot read it: " + assimp_error(file, importer.GetErrorString(), hint));
    if (scene->mNumMeshes == 0) {
      if (ext == "obj" && is_empty_obj(file, size)) return TriangleMesh{};
      throw IoError(file, "Assimp found no meshes in it");
    }
    check_scene_structure(file, *scene);

    // Meshes of points or lines only, and no polygons anywhere: nothing to
    // validate or triangulate. (Assimp's validation rejects face-less meshes.)
    bool any_faces = false;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) any_faces = any_faces || scene->mMeshes[m]->mNumFaces > 0;
    if (!any_faces) return TriangleMesh{};

    scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure);
    if (scene == nullptr)
      throw IoError(file, "Assimp's validation rejects it: " + assimp_error(file, importer.GetErrorString(), hint));
  } catch (const IoError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw IoError(file, "out of memory while Assimp read it");
  } catch (const std::exception& e) {
    throw IoError(file, "Assimp failed: " + assimp_error(file, e.what(), hint));
  } catch (...) {
    throw IoError(file, "Assimp failed with an unknown exception");
  }
  return convert_scene(file, *scene);
}

void write_obj(const TriangleMesh& mesh, const std::filesystem::path& file) {
  const std::size_t vertex_count = mesh.positions.size();
  for (std::size_t t = 0; t < mesh.indices.size(); ++t)
    for (std::uint32_t v : mesh.indices[t])
      if (v >= vertex_count)
        throw IoError(file, "cannot write OBJ: triangle " + to_string(t) + " has vertex index " + to_string(v) +
                                " but the mesh has " + to_string(vertex_count) + " vertices");

  errno = 0;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) {
    const int err = errno;
    std::error_code ec;
    const fs::path parent = file.parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw IoError(file, "cannot open for writing: directory " + parent.string() + " does not exist");
    throw IoError(file, "cannot open for writing: " +
                            (err ? std::generic_category().message(err) : std::string("open failed")));
  }

  std::string chunk;
  chunk.reserve(1 << 16);
  auto flush_if_full = [&]() {
    if (chunk.size() >= (1 << 16) - 256) {
      out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      chunk.clear();
    }
  };
  chunk += "# written by rtaccel: ";
  chunk += std::to_string(mesh.positions.size()) + " vertices, " + std::to_string(mesh.indices.size()) + " triangles\n";
  for (const Vec3f& p : mesh.positions) {
    chunk += "v ";
    chunk += format_coordinate(p.x);
    chunk += ' ';
    chunk += format_coordinate(p.y);
    chunk += ' ';
    chunk += format_coordinate(p.z);
    chunk += '\n';
    flush_if_full();
  }
  char number[16];
  for (const auto& tri : mesh.indices) {
    chunk += 'f';
    for (std::uint32_t v : tri) {
      chunk += ' ';
      const auto r = std::to_chars(number, number + sizeof number, std::uint64_t{v} + 1);
      chunk.append(number, r.ptr);
    }
    chunk += '\n';
    flush_if_full();
  }
  out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));

  errno = 0;
  out.flush();
  if (!out)
    throw IoError(file, "write failed: " + (errno ? std::generic_category().message(errno) : std::string("stream error")));
  out.close();
  if (!out)
    throw IoError(file, "write failed when closing: " +
                            (errno ? std::generic_category().message(errno) : std::string("stream error")));
}

}  // namespace rtaccel::io
