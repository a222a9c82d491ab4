// PLY guard: parses the header and walks the body the way Assimp 5.2's PLY
// reader would, rejecting what would make it allocate what a header claims,
// read past its data or misread values, then rewrites the header into the
// form Assimp reads correctly (see canonical_ply_header).
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "detail/format_guards.hpp"
#include "detail/text_scan.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::io::detail {
namespace {

namespace fs = std::filesystem;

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
  LineReader lines(data, 0);
  auto fail = [&](const std::string& what) {
    throw IoError(file, "PLY header line " + to_string(lines.line_number()) + ": " + what);
  };

  if (!lines.next() || !iequals(lines.line(), "ply"))
    throw IoError(file, "not a PLY file: it does not start with a \"ply\" line");
  if (!lines.next()) throw IoError(file, "truncated PLY header: no format line");
  {
    const auto words = split_words(lines.line());
    if (words.size() != 3 || words[0] != "format")
      fail("expected \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
    if (words[1] == "ascii") header.format = PlyFormat::ascii;
    else if (words[1] == "binary_little_endian") header.format = PlyFormat::binary_little_endian;
    else if (words[1] == "binary_big_endian") header.format = PlyFormat::binary_big_endian;
    else fail("unknown format \"" + printable(words[1]) + "\"");
  }

  bool seen_vertex = false, seen_face = false;
  for (;;) {
    if (!lines.next()) throw IoError(file, "truncated PLY header: no end_header line");
    const std::string_view line = lines.line();
    if (has_stray_line_end(line)) fail("contains a NUL, carriage return or form feed character");
    const auto words = split_words(line);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];

    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      if (words.size() != 1) fail("unexpected text after end_header");
      header.body_offset = lines.position();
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
  LineReader lines(data, header.body_offset);
  auto where = [&]() { return "PLY body line " + to_string(lines.line_number()) + ": "; };

  for (const PlyElement& element : header.elements) {
    for (std::uint64_t entry = 0; entry < element.count; ++entry) {
      if (!lines.next())
        throw IoError(file, "truncated PLY: the header declares " + to_string(element.count) + " \"" +
                                printable(element.name) + "\" entries but the file ends after " + to_string(entry));
      if (has_stray_line_end(lines.line()))
        throw IoError(file, where() + "contains a NUL, carriage return or form feed character");
      const auto words = split_words(lines.line());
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
  for (std::size_t i = lines.position(); i < data.size(); ++i) {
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

}  // namespace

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

}  // namespace rtaccel::io::detail
