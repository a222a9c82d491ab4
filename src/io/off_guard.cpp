// OFF guard: walks the file with the same tokenizing rules as Assimp 5.2's
// OFF reader (which first reads the whole file as text, NUL-terminated).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "detail/format_guards.hpp"
#include "detail/text_scan.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::io::detail {
namespace {

namespace fs = std::filesystem;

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

}  // namespace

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

}  // namespace rtaccel::io::detail
