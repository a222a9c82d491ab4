// Text helpers shared by the format guards and the importer: ASCII case
// folding, word splitting, strict integer parsing, line-by-line reading and
// making file text safe to quote in a message. Internal: not installed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rtaccel::io::detail {

std::string lowercase(std::string_view s);
bool iequals(std::string_view a, std::string_view b);
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Text from a file or from Assimp made safe for a one-line message.
std::string printable(std::string_view s, std::size_t max_len = 60);

// The words of a line, separated by spaces and tabs.
std::vector<std::string_view> split_words(std::string_view line);

// A non-negative decimal integer, all digits; nullopt otherwise or above `max`.
std::optional<std::uint64_t> parse_uint(std::string_view s, std::uint64_t max);

std::string to_string(std::uint64_t v);

// True when the line holds a NUL, CR or form feed: Assimp's line readers also
// end lines there, and a lone one can make them scan past their buffer.
bool has_stray_line_end(std::string_view line);

// Walks text one LF-terminated line at a time, dropping a CR before the LF,
// and counts the lines for messages.
class LineReader {
 public:
  LineReader(std::string_view data, std::size_t pos) : data_(data), pos_(pos) {}

  // Moves to the next line; false at the end of the data.
  bool next();
  std::string_view line() const { return line_; }
  std::size_t line_number() const { return line_number_; }
  // Offset of the first byte after the current line and its line break.
  std::size_t position() const { return pos_; }

 private:
  std::string_view data_;
  std::size_t pos_;
  std::size_t line_number_ = 0;
  std::string_view line_;
};

}  // namespace rtaccel::io::detail
